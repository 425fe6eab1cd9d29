# sources of bcid::metrics
