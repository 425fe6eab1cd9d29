#include <bcid/fem/material.hpp>

#include <bcid/core/error.hpp>

#include <gtest/gtest.h>

namespace bcid::fem {
namespace {

TEST(Material, LameParametersOfKnownValues) {
    const Lame l = lame_parameters(Material{5000.0, 0.45, 1000.0});
    EXPECT_NEAR(l.mu, 5000.0 / 2.9, 1e-10);
    EXPECT_NEAR(l.lambda, 5000.0 * 0.45 / (1.45 * 0.1), 1e-9);
}

TEST(Material, RejectsNonPhysicalConstants) {
    EXPECT_THROW(check_material(Material{5000.0, 0.5, 1000.0}, "scene.json"), Error);
    EXPECT_THROW(check_material(Material{5000.0, 0.7, 1000.0}, "scene.json"), Error);
    EXPECT_THROW(check_material(Material{-1.0, 0.3, 1000.0}, "scene.json"), Error);
    EXPECT_THROW(check_material(Material{5000.0, 0.3, -1.0}, "scene.json"), Error);
    try {
        check_material(Material{0.0, 0.3, 1.0}, "scene.json");
        FAIL();
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("scene.json"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("young_modulus"), std::string::npos);
    }
    EXPECT_NO_THROW(check_material(Material{5000.0, 0.49, 0.0}, "scene.json"));
}

}  // namespace
}  // namespace bcid::fem
