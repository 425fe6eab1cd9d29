// The bcid report's page: reads the data block bcid report wrote and draws it with Plotly.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("bcid-data").textContent);
  var S = D.summary;

  function fmt(x, digits) {
    if (x === null || x === undefined) return "";
    if (typeof x !== "number") return String(x);
    if (x === 0) return "0";
    var a = Math.abs(x);
    if (a >= 1e-3 && a < 1e5) {
      var t = x.toPrecision(digits || 4);
      return t.indexOf(".") >= 0 ? t.replace(/0+$/, "").replace(/\.$/, "") : t;
    }
    return x.toExponential((digits || 4) - 1);
  }
  function vec(v, digits) { return "(" + v.map(function (x) { return fmt(x, digits || 3); }).join(", ") + ")"; }
  function table(id, header, rows, textColumns) {
    var t = document.getElementById(id);
    var html = "<tr>" + header.map(function (h, i) {
      return "<th" + ((textColumns || []).indexOf(i) >= 0 ? " class=text" : "") + ">" + h + "</th>";
    }).join("") + "</tr>";
    rows.forEach(function (r) {
      html += "<tr>" + r.map(function (c, i) {
        return "<td" + ((textColumns || []).indexOf(i) >= 0 ? " class=text" : "") + ">" + c + "</td>";
      }).join("") + "</tr>";
    });
    t.innerHTML = html;
  }

  document.getElementById("title").textContent = D.title;
  document.getElementById("subtitle").textContent = D.subtitle;
  document.getElementById("footer").textContent = "bcid " + S.bcid_version + " (" + D.licence + "), " + D.generated;

  // The 3D view: surface coloured by nodal von Mises stress, the target, force cones, regions.
  var m = D.mesh;
  var traces = [{
    type: "mesh3d", name: "registered surface (von Mises, Pa)", showlegend: true,
    x: m.x, y: m.y, z: m.z, i: m.i, j: m.j, k: m.k, intensity: m.von_mises,
    colorscale: "Viridis", colorbar: { title: "von Mises (Pa)", len: 0.6 }, flatshading: false,
    hovertemplate: "von Mises %{intensity:.4g} Pa<extra></extra>"
  }];
  if (D.target) {
    var t = D.target;
    if (t.i.length > 0) {
      traces.push({ type: "mesh3d", name: "target surface", showlegend: true, visible: "legendonly",
        x: t.x, y: t.y, z: t.z, i: t.i, j: t.j, k: t.k, color: "#d62728", opacity: 0.35, hoverinfo: "skip" });
    } else {
      traces.push({ type: "scatter3d", mode: "markers", name: "target points", visible: "legendonly",
        x: t.x, y: t.y, z: t.z, marker: { size: 2, color: "#d62728" }, hoverinfo: "skip" });
    }
  }
  var f = D.forces;
  if (f.x.length > 0) {
    traces.push({ type: "cone", name: "identified forces (N)", showlegend: true, showscale: false,
      x: f.x, y: f.y, z: f.z, u: f.u, v: f.v, w: f.w, anchor: "tail", sizemode: "scaled", sizeref: 0.6,
      colorscale: [[0, "#ff7f0e"], [1, "#ff7f0e"]],
      hovertemplate: "force (%{u:.3g}, %{v:.3g}, %{w:.3g}) N<extra></extra>" });
  }
  var palette = ["#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"];
  D.regions.forEach(function (r, n) {
    traces.push({ type: "scatter3d", mode: "markers", name: "region " + n + " (" + r.kind + ")",
      x: r.x, y: r.y, z: r.z, marker: { size: 3, color: palette[n % palette.length] },
      hovertemplate: "region " + n + "<extra></extra>" });
  });
  Plotly.newPlot("view", traces, {
    margin: { l: 0, r: 0, t: 10, b: 0 }, legend: { x: 0, y: 1 },
    scene: { aspectmode: "data", camera: { eye: { x: 3.4, y: 2.5, z: 1.7 } },
             xaxis: { title: "x (m)" }, yaxis: { title: "y (m)" }, zaxis: { title: "z (m)" } }
  }, { responsive: true, displaylogo: false });

  // The summary's figures.
  var rows = [
    ["converged", S.converged ? "yes" : "no (" + (S.message || "") + ")"],
    ["source", S.source], ["target", S.target],
    ["nodes, tetrahedra", S.nodes + ", " + S.elements],
    ["material", S.material.law + ", E " + fmt(S.material.young_modulus_Pa) + " Pa, nu " + fmt(S.material.poisson_ratio) + ", rho " + fmt(S.material.density_kg_m3) + " kg/m^3"],
    ["gravity (m/s^2)", vec(S.gravity_m_s2)],
    ["control points", S.control_points],
    ["Newton iterations (approach)", S.iterations + " (" + S.approach.iterations + ")"],
    ["relative residual", fmt(S.relative_residual)],
    ["mean / max control point distance (m)", fmt(S.mean_control_point_distance_m) + " / " + fmt(S.max_control_point_distance_m)],
    ["identified resultant (N)", vec(S.identified_resultant_N, 4)],
    ["total weight (N)", fmt(S.total_weight_N)],
    ["regions", S.regions],
    ["wall time (s)", fmt(S.wall_time_s, 3)]
  ];
  (S.warnings || []).forEach(function (w) { rows.push(["warning", "<span class=warn>" + w + "</span>"]); });
  table("summary", ["", "value"], rows, [0, 1]);

  table("regions", ["region", "kind", "nodes", "area (m^2)", "centroid (m)", "resultant (N)", "|resultant| (N)", "mean pressure (Pa)"],
    D.regions.map(function (r, n) {
      var mag = Math.sqrt(r.resultant_N.reduce(function (s, x) { return s + x * x; }, 0));
      return [n, r.kind, r.nodes, fmt(r.area_m2), vec(r.centroid_m, 4), vec(r.resultant_N, 4), fmt(mag), fmt(r.mean_pressure_Pa)];
    }), [1]);

  // Convergence of the last Newton solve.
  var h = S.history || [];
  Plotly.newPlot("convergence", [
    { x: h.map(function (e) { return e.iteration; }), y: h.map(function (e) { return Math.max(e.residual_N, 1e-300); }),
      mode: "lines+markers", name: "equilibrium residual (N)" },
    { x: h.map(function (e) { return e.iteration; }), y: h.map(function (e) { return Math.max(e.violation_m, 1e-300); }),
      mode: "lines+markers", name: "largest violation (m)", yaxis: "y2" }
  ], { margin: { t: 20 }, xaxis: { title: "Newton iteration (exact rows)" },
       yaxis: { type: "log", title: "residual (N)", exponentformat: "e" },
       yaxis2: { type: "log", title: "violation (m)", overlaying: "y", side: "right", exponentformat: "e" },
       legend: { x: 0.55, y: 1 } }, { displaylogo: false });

  // With a truth: the evaluation's figures.
  if (D.truth) {
    var T = D.truth;
    document.getElementById("truth-section").style.display = "";
    var e = T.von_mises_rel_error, loc = T.forces.localisation;
    table("truth-summary", ["", "value"], [
      ["von Mises relative error: mean, median, max", fmt(100 * e.mean, 3) + " %, " + fmt(100 * e.median, 3) + " %, " + fmt(100 * e.max, 3) + " %"],
      ["outliers", e.outliers],
      ["localisation precision, recall", fmt(loc.precision, 3) + ", " + fmt(loc.recall, 3)],
      ["largest position error (m)", fmt(T.displacement_error_m.max)],
      ["Hausdorff distance (m)", fmt(T.surface_distance_m.max)],
      ["resultant error", fmt(T.forces.resultant_rel_error)]
    ], [0, 1]);
    Plotly.newPlot("boxplot", [{
      type: "box", name: "nodes", x: ["nodes (" + e.n + ")"], q1: [100 * e.q1], median: [100 * e.median], q3: [100 * e.q3],
      lowerfence: [100 * e.whisker_low], upperfence: [100 * e.whisker_high], mean: [100 * e.mean],
      boxmean: true, marker: { color: "#1f77b4" }
    }], { title: { text: "nodal von Mises error (%)", font: { size: 13 } }, margin: { t: 40 },
          yaxis: { title: "relative error (%)" } }, { displaylogo: false });
    var regions = (T.forces.truth_regions && T.forces.truth_regions.regions) || [];
    var labels = regions.map(function (r, n) { return "truth region " + n + " (" + r.kind + ")"; });
    function norm(v) { return Math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
    Plotly.newPlot("force-comparison", [
      { type: "bar", name: "truth", x: labels, y: regions.map(function (r) { return norm(r.truth_resultant_N); }) },
      { type: "bar", name: "identified near it", x: labels, y: regions.map(function (r) { return norm(r.identified_resultant_N); }) }
    ], { title: { text: "force per truth region (N)", font: { size: 13 } }, margin: { t: 40 }, barmode: "group" },
       { displaylogo: false });
  }
  document.body.setAttribute("data-ready", "1");
})();
