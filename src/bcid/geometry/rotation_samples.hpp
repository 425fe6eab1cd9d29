// Finite sets of rotations covering SO(3): the cube's rotation group and a uniform spiral.
#pragma once

#include <bcid/core/types.hpp>

#include <vector>

namespace bcid::geometry {

/// The 24 rotations of the cube (signed permutation matrices of determinant +1), identity first:
/// composed with two principal frames, every pairing of their axes with every sign choice.
std::vector<Mat3> cube_rotations();

/// `count` rotations spread uniformly over SO(3), deterministic (super-Fibonacci spiral, Alexa
/// 2022, "Super-Fibonacci Spirals: Fast, Low-Discrepancy Sampling of SO(3)", Algorithm 1).
/// Empty for count <= 0.
std::vector<Mat3> uniform_rotations(Index count);

}  // namespace bcid::geometry
