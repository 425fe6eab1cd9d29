// bcid report: the registration's mesh, forces, regions, target, convergence and, with a truth,
// the evaluation's figures, in one HTML file drawn by Plotly.
#include "commands/report.hpp"

#include "commands/commands.hpp"
#include "commands/common.hpp"
#include "config/json_reader.hpp"

#include <bcid/core/atomic_file.hpp>
#include <bcid/core/error.hpp>
#include <bcid/core/units.hpp>
#include <bcid/mesh/extract_boundary.hpp>
#include <bcid/mesh/io/read_arrays.hpp>
#include <bcid/mesh/io/read_target.hpp>

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <system_error>

namespace bcid::app {

namespace fs = std::filesystem;

namespace {

std::string read_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) fail("{}: cannot open the file (missing or unreadable)", path.string());
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

bool has_assets(const fs::path& dir) {
    std::error_code ec;
    return fs::is_regular_file(dir / "plotly.min.js", ec) && fs::is_regular_file(dir / "template.html", ec) &&
           fs::is_regular_file(dir / "report.js", ec);
}

// Coordinates as three arrays (Plotly's x, y, z), rounded to 1e-9 m to keep the file small.
void put_xyz(nlohmann::json& j, const MatX3& p) {
    std::vector<double> x(p.rows()), y(p.rows()), z(p.rows());
    const auto r = [](double v) { return std::round(v * 1e9) / 1e9; };
    for (Index i = 0; i < p.rows(); ++i) {
        x[i] = r(p(i, 0));
        y[i] = r(p(i, 1));
        z[i] = r(p(i, 2));
    }
    j["x"] = x;
    j["y"] = y;
    j["z"] = z;
}

void put_faces(nlohmann::json& j, const MatX3i& f) {
    std::vector<int> a(f.rows()), b(f.rows()), c(f.rows());
    for (Index t = 0; t < f.rows(); ++t) {
        a[t] = f(t, 0);
        b[t] = f(t, 1);
        c[t] = f(t, 2);
    }
    j["i"] = a;
    j["j"] = b;
    j["k"] = c;
}

// The target as the registration used it: read in its unit, moved by the rigid alignment if any
// (x_source = R x_target + t).
std::optional<nlohmann::json> target_json(const nlohmann::json& summary, std::string& note) {
    if (!summary.contains("target") || !summary["target"].is_string()) return std::nullopt;
    fs::path path = summary["target"].get<std::string>();
    if (path.is_relative() && summary.contains("run") && summary["run"].contains("working_directory"))
        path = fs::path(summary["run"]["working_directory"].get<std::string>()) / path;
    const std::string unit = summary.value("target_length_unit", std::string("m"));
    mesh::io::TargetInput t;
    try {
        t = mesh::io::read_target(path, parse_length_unit(unit));
    } catch (const Error& e) {
        note = fmt::format("the target is not shown ({})", e.what());
        return std::nullopt;
    }
    if (summary.contains("alignment")) {
        const auto& a = summary["alignment"];
        Mat3 R;
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) R(i, k) = a["rotation"][i][k].get<double>();
        const Vec3 tr(a["translation_m"][0].get<double>(), a["translation_m"][1].get<double>(),
                      a["translation_m"][2].get<double>());
        for (Index i = 0; i < t.positions.rows(); ++i)
            t.positions.row(i) = (R * Vec3(t.positions.row(i).transpose()) + tr).transpose();
    }
    nlohmann::json j;
    put_xyz(j, t.positions);
    put_faces(j, t.faces);
    return j;
}

}  // namespace

fs::path report_assets() {
    std::vector<fs::path> candidates;
    if (const char* env = std::getenv("BCID_REPORT_ASSETS"); env != nullptr && *env != '\0')
        candidates.emplace_back(env);
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path dir = exe.parent_path();
        candidates.push_back(dir / "share" / "bcid" / "report");          // the build tree's tool
        candidates.push_back(dir / ".." / "share" / "bcid" / "report");   // installed, or build/tests
    }
    std::string looked;
    for (const fs::path& c : candidates) {
        if (has_assets(c)) return c.lexically_normal();
        looked += (looked.empty() ? "" : ", ") + c.lexically_normal().string();
    }
    fail("the report's assets (plotly.min.js, template.html, report.js) are not installed (looked in {}); "
         "build with npm available (BCID_BUILD_REPORT) or set BCID_REPORT_ASSETS",
         looked.empty() ? "nowhere" : looked);
}

void write_report(const fs::path& registration, const fs::path& output,
                  const std::optional<fs::path>& evaluation) {
    const nlohmann::json summary = read_json_file((registration / "summary.json").string());
    if (!summary.value("converged", false))
        fail("{}: the registration did not converge: there is no result to report",
             (registration / "summary.json").string());
    const nlohmann::json bc = read_json_file((registration / "boundary_conditions.json").string());
    const mesh::io::MeshWithArrays reg = mesh::io::read_arrays(registration / "registered.vtu");
    const MatX3& x = reg.mesh.rest_positions;  // the file's points: the registered positions
    const VecX vm = mesh::io::point_array(reg, "von_mises", 1).col(0);
    const MatX3 force = mesh::io::point_array(reg, "constraint_force", 3);
    const mesh::BoundarySurface boundary = mesh::extract_boundary(reg.mesh.tets, x.rows());
    const mesh::SurfaceMesh surface = boundary.compact(x);

    nlohmann::json data;
    data["summary"] = summary;
    data["licence"] = summary.contains("run") ? summary["run"].value("licence", "") : "";
    data["title"] = fmt::format("{} registered onto {}", summary.value("source", "?"), summary.value("target", "?"));
    nlohmann::json mesh_j;
    put_xyz(mesh_j, surface.positions);
    put_faces(mesh_j, surface.faces);
    std::vector<double> stress(boundary.nodes.size());
    for (Index k = 0; k < boundary.nodes.size(); ++k) stress[k] = vm[boundary.nodes[k]];
    mesh_j["von_mises"] = stress;
    data["mesh"] = mesh_j;
    // Force glyphs: surface nodes whose force is at least 5 % of the largest.
    double largest = 0.0;
    for (Index i = 0; i < force.rows(); ++i) largest = std::max(largest, force.row(i).norm());
    std::vector<Index> glyphs;
    for (Index k = 0; k < boundary.nodes.size(); ++k)
        if (largest > 0.0 && force.row(boundary.nodes[k]).norm() >= 0.05 * largest) glyphs.push_back(boundary.nodes[k]);
    MatX3 at(static_cast<Index>(glyphs.size()), 3), f(static_cast<Index>(glyphs.size()), 3);
    for (size_t g = 0; g < glyphs.size(); ++g) {
        at.row(static_cast<Index>(g)) = x.row(glyphs[g]);
        f.row(static_cast<Index>(g)) = force.row(glyphs[g]);
    }
    nlohmann::json forces_j;
    put_xyz(forces_j, at);
    std::vector<double> u(glyphs.size()), v(glyphs.size()), w(glyphs.size());
    for (size_t g = 0; g < glyphs.size(); ++g) {
        u[g] = f(static_cast<Index>(g), 0);
        v[g] = f(static_cast<Index>(g), 1);
        w[g] = f(static_cast<Index>(g), 2);
    }
    forces_j["u"] = u;
    forces_j["v"] = v;
    forces_j["w"] = w;
    data["forces"] = forces_j;
    nlohmann::json regions = nlohmann::json::array();
    for (const auto& r : bc.at("regions")) {
        nlohmann::json g = r;
        const std::vector<Index> ids = r.at("node_ids").get<std::vector<Index>>();
        MatX3 p(static_cast<Index>(ids.size()), 3);
        for (size_t k = 0; k < ids.size(); ++k) {
            if (ids[k] < 0 || ids[k] >= x.rows())
                fail("{}: region node {} is not a node of registered.vtu", (registration / "boundary_conditions.json").string(), ids[k]);
            p.row(static_cast<Index>(k)) = x.row(ids[k]);
        }
        g.erase("node_ids");
        put_xyz(g, p);
        regions.push_back(g);
    }
    data["regions"] = regions;
    std::string note;
    const std::optional<nlohmann::json> target = target_json(summary, note);
    data["target"] = target ? *target : nlohmann::json(nullptr);
    data["truth"] = nullptr;
    std::string subtitle = fmt::format("{} nodes, {} tetrahedra; {} regions; from {}", summary.value("nodes", 0),
                                       summary.value("elements", 0), regions.size(), registration.string());
    if (evaluation) {
        data["truth"] = read_json_file((*evaluation / "metrics.json").string());
        subtitle += fmt::format("; evaluated against {}", data["truth"].value("truth", std::string("the truth")));
    }
    if (!note.empty()) subtitle += "; " + note;
    data["subtitle"] = subtitle;
    data["generated"] = fmt::format("written by bcid report from {}", registration.string());

    // "</" never appears inside a <script> block of the page: JSON allows "<\/".
    std::string json = data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    for (size_t pos = 0; (pos = json.find("</", pos)) != std::string::npos; pos += 3) json.replace(pos, 2, "<\\/");
    const fs::path assets = report_assets();  // after the inputs: their errors come first
    std::string page = read_text(assets / "template.html");
    const auto put = [&page](const std::string& key, const std::string& value) {
        const size_t at_key = page.find(key);
        if (at_key == std::string::npos) fail("the report template has no {}", key);
        page.replace(at_key, key.size(), value);
    };
    std::string title = data["title"].get<std::string>();
    for (size_t pos = 0; (pos = title.find('<', pos)) != std::string::npos;) title.replace(pos, 1, "&lt;");
    put("@TITLE@", title);
    put("@PLOTLY@", read_text(assets / "plotly.min.js"));
    put("@DATA@", json);
    put("@APP@", read_text(assets / "report.js"));
    write_file_atomically(output, page);
}

int run_report(const ReportOptions& options) {
    try {
        std::optional<fs::path> evaluation;
        if (options.evaluation) evaluation = *options.evaluation;
        write_report(options.dir, options.output, evaluation);
        if (!options.quiet) make_stderr_logger(false).info("wrote {}", options.output);
        return kExitOk;
    } catch (const std::exception& e) {
        return exit_after_error(e);
    }
}

}  // namespace bcid::app
