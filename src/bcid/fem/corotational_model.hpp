// The FE model of a tet mesh: rest-state precomputation, internal forces, global stiffness,
// lumped mass and stresses, for the material's law (co-rotational linear, the default, or
// hyperelastic: St. Venant-Kirchhoff, neo-Hookean).
#pragma once

#include <bcid/core/types.hpp>
#include <bcid/fem/corotation.hpp>
#include <bcid/fem/element_stress.hpp>
#include <bcid/fem/material.hpp>
#include <bcid/fem/tet_shape.hpp>
#include <bcid/linalg/assembly_pattern.hpp>
#include <bcid/mesh/tet_mesh.hpp>

#include <vector>

namespace bcid::fem {

/// What one evaluation of the model returns.
struct ModelEvaluation {
    VecX internal_forces;      ///< (3#V) f_int(x) (N)
    SparseMatrix stiffness;    ///< (3#V x 3#V) K = -d f_int / dx (N/m), both triangles stored
    double strain_energy = 0.0;  ///< J
    Index tangent_fallbacks = 0;  ///< elements where the consistent tangent fell back to R K R^T
    Index inverted_elements = 0;  ///< elements with det F <= 0 (a neo-Hookean one has no energy there)
    VecX element_energy;       ///< (#T) strain energy of each tet (J), summed in tet order
    /// (#T) each tet's rotation and strain under the co-rotational law (empty under another),
    /// kept by evaluate_forces_into and evaluate_into for assemble_stiffness_into and
    /// element_von_mises; 144 bytes a tet.
    std::vector<CorotatedState> element_states;
};

/// Owns the rest-state data of a mesh (shapes, volumes, sparsity pattern); evaluations are pure.
/// The element loop runs in parallel (TBB) over blocks of 128 consecutive tets, coloured so that
/// blocks of one colour share no node, one colour after the other: every nodal sum is taken in
/// the same order whatever the thread count, so the results are bit-identical for 1 and N threads.
class CorotationalModel {
public:
    /// Precomputes the rest state; throws bcid::Error (naming `source`) for an invalid mesh or
    /// material (see mesh::check_for_simulation, check_material).
    CorotationalModel(const mesh::TetMesh& mesh, const Material& material,
                      const std::string& source = "mesh");

    [[nodiscard]] Index num_nodes() const { return m_rest_positions.rows(); }
    [[nodiscard]] Index num_dofs() const { return 3 * num_nodes(); }
    [[nodiscard]] const MatX3& rest_positions() const { return m_rest_positions; }
    [[nodiscard]] const MatX4i& tets() const { return m_tets; }
    [[nodiscard]] const Material& material() const { return m_material; }
    [[nodiscard]] const VecX& rest_volumes() const { return m_rest_volumes; }

    /// Lumped nodal masses (#V, kg): a quarter of each incident tet's rest mass.
    [[nodiscard]] VecX lumped_masses() const;
    /// Nodal gravity forces m_i g (3#V, N) for acceleration g (m/s^2).
    [[nodiscard]] VecX gravity_forces(const Vec3& gravity) const;

    /// Internal forces, strain energy and (if with_stiffness) the tangent at the configuration
    /// x = X + u given by its displacements u (#V x 3, m). Displacements rather than positions
    /// are the state so that F = I + Du Dm^-1 keeps the digits of small displacements.
    [[nodiscard]] ModelEvaluation evaluate(const MatX3& displacements, Tangent tangent,
                                           bool with_stiffness = true) const;
    /// As evaluate(), into `out`, reusing its storage (no allocation when called again).
    void evaluate_into(const MatX3& displacements, Tangent tangent, bool with_stiffness,
                       ModelEvaluation& out) const;
    /// The co-rotational law's forces and energies, evaluate_into's first pass: each tet's state
    /// is kept in out.element_states, so that the stiffness is assembled later only if it is
    /// wanted (a Newton iteration that converges needs none) and the stresses read without
    /// another polar decomposition. The stiffness in `out` is left as it was.
    void evaluate_forces_into(const MatX3& displacements, ModelEvaluation& out) const;
    /// The co-rotational stiffness from the states evaluate_forces_into kept: evaluate_into's
    /// second pass.
    void assemble_stiffness_into(Tangent tangent, ModelEvaluation& out) const;
    /// Element von Mises stresses (Pa) from the states evaluate_forces_into kept: von_mises_stress's
    /// element values at those displacements, to the bit.
    [[nodiscard]] VecX element_von_mises(const ModelEvaluation& evaluation) const;
    /// Element von Mises stresses (#T, Pa) with their volume-weighted nodal means.
    [[nodiscard]] VonMisesField von_mises_field(VecX element) const;
    /// Internal forces f_int(X + u) (3#V, N) for displacements u (#V x 3, m).
    [[nodiscard]] VecX internal_forces(const MatX3& displacements) const;
    /// Linear small-strain stiffness at the rest state (N/m).
    [[nodiscard]] SparseMatrix linear_stiffness() const;
    /// Element and nodal von Mises stresses (Pa) for displacements u (#V x 3, m).
    [[nodiscard]] VonMisesField von_mises_stress(const MatX3& displacements) const;
    /// Displacement gradient H = Du Dm^-1 (F = I + H) of tet t for displacements u (#V x 3, m).
    [[nodiscard]] Mat3 displacement_gradient(const MatX3& displacements, Index t) const;
    /// Tets with det F <= 0 (inverted or flat) for displacements u (#V x 3, m), whatever the
    /// law: the co-rotational one gives them a finite energy and a force, a neo-Hookean one none.
    [[nodiscard]] Index count_inverted_elements(const MatX3& displacements) const;
    /// det F of every tet (its volume over its rest volume) for displacements u (#V x 3, m).
    [[nodiscard]] VecX volume_ratios(const MatX3& displacements) const;

private:
    MatX3 m_rest_positions;
    MatX4i m_tets;
    Material m_material;
    Lame m_lame;
    std::vector<TetShape> m_shapes;
    VecX m_rest_volumes;
    linalg::AssemblyPattern m_pattern;
    // K's values set to zero on the model's pattern (allocated with it if K has another).
    void zero_stiffness(SparseMatrix& K) const;
    // Calls element(t) for every tet, colour after colour, the blocks of a colour in parallel.
    template <class Element>
    void for_each_element(const Element& element) const;
    // Calls block(first, last) for every block of consecutive tets [first, last), in the same
    // order as for_each_element visits them.
    template <class Block>
    void for_each_block(const Block& block) const;
    std::vector<std::vector<Index>> m_colours;  ///< blocks by colour (no two of a colour share a node)
};

}  // namespace bcid::fem
