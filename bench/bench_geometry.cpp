// Geometry benchmarks (PN surface build, closest-point queries): filled in by the PN-surface work.
