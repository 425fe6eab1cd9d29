# sources of bcid::geometry
