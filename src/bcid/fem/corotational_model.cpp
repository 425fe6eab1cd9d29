// Global assembly of the co-rotational model (element loop, scatter into a fixed pattern).
#include <bcid/fem/corotational_model.hpp>

#include <bcid/core/error.hpp>
#include <bcid/fem/element_stiffness.hpp>
#include <bcid/fem/hyperelastic.hpp>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>

namespace bcid::fem {

namespace {
Vec3 node(const MatX3& positions, int i) { return positions.row(i).transpose(); }

// Blocks of consecutive tets (a mesh's tet order keeps some locality), coloured greedily in
// order: each block takes the first colour that none of its nodes has yet.
constexpr Index kBlock = 128;

std::vector<std::vector<Index>> colour_blocks(const MatX4i& tets, Index num_nodes) {
    std::vector<std::vector<Index>> colours;
    std::vector<std::vector<std::uint64_t>> used(static_cast<size_t>(num_nodes));  // colour bit sets
    const Index blocks = (tets.rows() + kBlock - 1) / kBlock;
    for (Index b = 0; b < blocks; ++b) {
        const Index first = b * kBlock, last = std::min(tets.rows(), first + kBlock);
        size_t c = 0;
        for (;; ++c) {
            const size_t word = c / 64;
            const std::uint64_t bit = std::uint64_t{1} << (c % 64);
            bool free = true;
            for (Index t = first; t < last && free; ++t)
                for (int a = 0; a < 4 && free; ++a) {
                    const auto& u = used[static_cast<size_t>(tets(t, a))];
                    free = !(word < u.size() && (u[word] & bit));
                }
            if (free) break;
        }
        for (Index t = first; t < last; ++t)
            for (int a = 0; a < 4; ++a) {
                auto& u = used[static_cast<size_t>(tets(t, a))];
                if (u.size() <= c / 64) u.resize(c / 64 + 1, 0);
                u[c / 64] |= std::uint64_t{1} << (c % 64);
            }
        if (colours.size() <= c) colours.resize(c + 1);
        colours[c].push_back(b);
    }
    return colours;
}
}  // namespace

CorotationalModel::CorotationalModel(const mesh::TetMesh& mesh, const Material& material,
                                     const std::string& source)
    : m_rest_positions(mesh.rest_positions),
      m_tets(mesh.tets),
      m_material(material),
      m_lame{},
      m_pattern((mesh::check_for_simulation(mesh, source), mesh.tets), mesh.num_nodes()) {
    check_material(material, source);
    m_lame = lame_parameters(material);
    m_shapes.reserve(static_cast<size_t>(m_tets.rows()));
    m_rest_volumes.resize(m_tets.rows());
    for (Index t = 0; t < m_tets.rows(); ++t) {
        m_shapes.push_back(tet_shape(node(m_rest_positions, m_tets(t, 0)),
                                     node(m_rest_positions, m_tets(t, 1)),
                                     node(m_rest_positions, m_tets(t, 2)),
                                     node(m_rest_positions, m_tets(t, 3))));
        m_rest_volumes[t] = m_shapes.back().rest_volume;
    }
    m_colours = colour_blocks(m_tets, num_nodes());
}

VecX CorotationalModel::lumped_masses() const {
    VecX m = VecX::Zero(num_nodes());
    for (Index t = 0; t < m_tets.rows(); ++t)
        for (int a = 0; a < 4; ++a) m[m_tets(t, a)] += 0.25 * m_material.density * m_rest_volumes[t];
    return m;
}

VecX CorotationalModel::gravity_forces(const Vec3& gravity) const {
    const VecX m = lumped_masses();
    VecX f(num_dofs());
    for (Index i = 0; i < num_nodes(); ++i) f.segment<3>(3 * i) = m[i] * gravity;
    return f;
}

Mat3 CorotationalModel::displacement_gradient(const MatX3& displacements, Index t) const {
    return fem::deformation_gradient(m_shapes[static_cast<size_t>(t)],
                                     node(displacements, m_tets(t, 0)), node(displacements, m_tets(t, 1)),
                                     node(displacements, m_tets(t, 2)), node(displacements, m_tets(t, 3)));
}

ModelEvaluation CorotationalModel::evaluate(const MatX3& displacements, Tangent tangent,
                                            bool with_stiffness) const {
    ModelEvaluation out;
    evaluate_into(displacements, tangent, with_stiffness, out);
    return out;
}

void CorotationalModel::evaluate_into(const MatX3& displacements, Tangent tangent,
                                      bool with_stiffness, ModelEvaluation& out) const {
    if (m_material.law == MaterialLaw::Corotational) {
        // The forces' pass keeps each tet's rotation and strain; the stiffness is a second pass
        // over them, so that a caller can stop after the first (evaluate_forces_into).
        evaluate_forces_into(displacements, out);
        if (with_stiffness) assemble_stiffness_into(tangent, out);
        return;
    }
    BCID_ASSERT(displacements.rows() == num_nodes(), "displacements size");
    out.internal_forces.setZero(num_dofs());
    out.strain_energy = 0.0;
    out.tangent_fallbacks = 0;
    out.inverted_elements = 0;
    out.element_states.clear();
    if (with_stiffness) zero_stiffness(out.stiffness);
    const MaterialLaw law = m_material.law;
    out.element_energy.resize(m_tets.rows());
    std::atomic<Index> inverted{0};
    // One tet: its energy, its nodal forces and stiffness added in place (no other tet of its
    // colour touches its nodes).
    for_each_element([&](Index t) {
        const TetShape& shape = m_shapes[static_cast<size_t>(t)];
        const HyperelasticStress s = hyperelastic_stress(law, displacement_gradient(displacements, t), m_lame);
        if (!(s.J > 0.0)) inverted.fetch_add(1, std::memory_order_relaxed);
        out.element_energy[t] = shape.rest_volume * s.energy_density;
        const Vec12 fe = element_force(shape, s.first_piola);
        if (with_stiffness)
            m_pattern.scatter_add(t, element_stiffness(shape, hyperelastic_tangent(law, s, m_lame, tangent)),
                                  out.stiffness);
        for (int a = 0; a < 4; ++a) out.internal_forces.segment<3>(3 * m_tets(t, a)) += fe.segment<3>(3 * a);
    });
    for (Index t = 0; t < m_tets.rows(); ++t) out.strain_energy += out.element_energy[t];
    out.inverted_elements = inverted.load();
}

void CorotationalModel::zero_stiffness(SparseMatrix& K) const {
    if (K.rows() == num_dofs() && K.isCompressed() && K.nonZeros() == m_pattern.nonzeros())
        std::fill_n(K.valuePtr(), K.nonZeros(), 0.0);
    else
        K = m_pattern.zero_matrix();
}

template <class Element>
void CorotationalModel::for_each_element(const Element& element) const {
    for (const std::vector<Index>& colour : m_colours)
        tbb::parallel_for(tbb::blocked_range<size_t>(0, colour.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t k = r.begin(); k != r.end(); ++k)
                for (Index t = colour[k] * kBlock, last = std::min(m_tets.rows(), t + kBlock); t < last; ++t) element(t);
        });
}

template <class Block>
void CorotationalModel::for_each_block(const Block& block) const {
    for (const std::vector<Index>& colour : m_colours)
        tbb::parallel_for(tbb::blocked_range<size_t>(0, colour.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
            for (size_t k = r.begin(); k != r.end(); ++k) {
                const Index first = colour[k] * kBlock;
                block(first, std::min(m_tets.rows(), first + kBlock));
            }
        });
}

void CorotationalModel::evaluate_forces_into(const MatX3& displacements, ModelEvaluation& out) const {
    BCID_ASSERT(displacements.rows() == num_nodes(), "displacements size");
    BCID_ASSERT(m_material.law == MaterialLaw::Corotational, "forces with kept states: the co-rotational law");
    out.internal_forces.setZero(num_dofs());
    out.strain_energy = 0.0;
    out.tangent_fallbacks = 0;
    out.inverted_elements = 0;
    out.element_energy.resize(m_tets.rows());
    out.element_states.resize(static_cast<size_t>(m_tets.rows()));
    // A block's polar decompositions first, as one batch (four side by side where the CPU has
    // AVX; the same doubles as one by one), then its tets' stresses and forces in order.
    for_each_block([&](Index first, Index last) {
        const Index count = last - first;
        std::array<Mat3, kBlock> gradients;
        std::array<linalg::PolarDecomposition, kBlock> polar;
        for (Index i = 0; i < count; ++i) gradients[static_cast<size_t>(i)] = displacement_gradient(displacements, first + i);
        for (Index i = count; i < kBlock; ++i) gradients[static_cast<size_t>(i)].setZero();  // never read
        linalg::polar_decompositions_near_identity(gradients.data(), polar.data(), count);
        for (Index t = first; t < last; ++t) {
            const TetShape& shape = m_shapes[static_cast<size_t>(t)];
            const CorotatedStress s = corotated_stress_from_polar(polar[static_cast<size_t>(t - first)], m_lame);
            out.element_states[static_cast<size_t>(t)] = {s.polar.rotation, s.strain};
            out.element_energy[t] = shape.rest_volume * s.energy_density;
            const Vec12 fe = element_force(shape, s.first_piola);
            for (int a = 0; a < 4; ++a) out.internal_forces.segment<3>(3 * m_tets(t, a)) += fe.segment<3>(3 * a);
        }
    });
    for (Index t = 0; t < m_tets.rows(); ++t) out.strain_energy += out.element_energy[t];
}

void CorotationalModel::assemble_stiffness_into(Tangent tangent, ModelEvaluation& out) const {
    BCID_ASSERT(static_cast<Index>(out.element_states.size()) == m_tets.rows(),
                "the stiffness from kept states: evaluate_forces_into first");
    zero_stiffness(out.stiffness);
    std::atomic<Index> fallbacks{0};
    // Four tets' matrices at once where the CPU allows (the same doubles), scattered in the tets'
    // order, so that every entry of K takes the same additions in the same order.
    for_each_block([&](Index first, Index last) {
        Index t = first;
        StiffnessLanes lanes;
        for (; t + 4 <= last; t += 4) {
            const TetShape* const shapes[4] = {&m_shapes[static_cast<size_t>(t)], &m_shapes[static_cast<size_t>(t + 1)],
                                               &m_shapes[static_cast<size_t>(t + 2)], &m_shapes[static_cast<size_t>(t + 3)]};
            const CorotatedState* const kept[4] = {
                &out.element_states[static_cast<size_t>(t)], &out.element_states[static_cast<size_t>(t + 1)],
                &out.element_states[static_cast<size_t>(t + 2)], &out.element_states[static_cast<size_t>(t + 3)]};
            bool fell_back[4] = {false, false, false, false};
            if (!corotated_element_stiffness_four(shapes, kept, m_lame, tangent, lanes, fell_back)) break;
            for (int l = 0; l < 4; ++l) {
                if (fell_back[l]) fallbacks.fetch_add(1, std::memory_order_relaxed);
                m_pattern.scatter_add(t + l, lanes.entry, l, out.stiffness);
            }
        }
        for (; t < last; ++t) {
            bool fell_back = false;
            const Mat12 Ke = corotated_element_stiffness(m_shapes[static_cast<size_t>(t)],
                                                         out.element_states[static_cast<size_t>(t)], m_lame, tangent,
                                                         &fell_back);
            if (fell_back) fallbacks.fetch_add(1, std::memory_order_relaxed);
            m_pattern.scatter_add(t, Ke, out.stiffness);
        }
    });
    out.tangent_fallbacks = fallbacks.load();
}

VecX CorotationalModel::element_von_mises(const ModelEvaluation& evaluation) const {
    BCID_ASSERT(static_cast<Index>(evaluation.element_states.size()) == m_tets.rows(),
                "stresses from kept states: evaluate_forces_into first");
    VecX out(m_tets.rows());
    for (Index t = 0; t < m_tets.rows(); ++t)
        out[t] = von_mises(corotated_stress_of_strain(evaluation.element_states[static_cast<size_t>(t)].strain, m_lame));
    return out;
}

VonMisesField CorotationalModel::von_mises_field(VecX element) const {
    BCID_ASSERT(element.size() == m_tets.rows(), "one stress per tet");
    VonMisesField field;
    field.nodal = volume_weighted_nodal_mean(m_tets, m_rest_volumes, element, num_nodes());
    field.element = std::move(element);
    return field;
}

VecX CorotationalModel::volume_ratios(const MatX3& displacements) const {
    BCID_ASSERT(displacements.rows() == num_nodes(), "displacements size");
    VecX J(m_tets.rows());
    for (Index t = 0; t < m_tets.rows(); ++t)
        J[t] = (Mat3::Identity() + displacement_gradient(displacements, t)).determinant();
    return J;
}

Index CorotationalModel::count_inverted_elements(const MatX3& displacements) const {
    return static_cast<Index>((volume_ratios(displacements).array() <= 0.0).count());
}

VecX CorotationalModel::internal_forces(const MatX3& displacements) const {
    return evaluate(displacements, Tangent::RotatedLinear, false).internal_forces;
}

SparseMatrix CorotationalModel::linear_stiffness() const {
    SparseMatrix K = m_pattern.zero_matrix();
    for (Index t = 0; t < m_tets.rows(); ++t)
        m_pattern.scatter_add(t, linear_element_stiffness(m_shapes[static_cast<size_t>(t)], m_lame), K);
    return K;
}

VonMisesField CorotationalModel::von_mises_stress(const MatX3& displacements) const {
    VecX element(m_tets.rows());
    for (Index t = 0; t < m_tets.rows(); ++t) {
        const Mat3 H = displacement_gradient(displacements, t);
        element[t] = m_material.law == MaterialLaw::Corotational
                         ? von_mises(corotated_stress_from_gradient(H, m_lame).stress)
                         : von_mises(hyperelastic_stress(m_material.law, H, m_lame).cauchy);
    }
    return von_mises_field(std::move(element));
}

}  // namespace bcid::fem
