# tests of bcid::registration
