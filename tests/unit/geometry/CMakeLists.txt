# tests of bcid::geometry (PN surface, closest point, BVH)
