# tests of bcid::metrics
