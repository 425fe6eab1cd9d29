"""bcid export: the identified boundary conditions of a registration as a bcid scene (closed loop
through bcid simulate), a SOFA scene and an FEBio model (parsed back as XML) and a CSV table.
Run with /usr/bin/python3 (numpy, meshio)."""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import meshio
import numpy as np

ARGS = None

# The element names of febio_spec 4.0 that the export may write (FEBio 4 user manual, chapter 3).
FEBIO_NAMES = {
    "febio_spec", "Module", "Control", "analysis", "time_steps", "step_size", "solver", "Material",
    "material", "density", "E", "v", "Mesh", "Nodes", "node", "Elements", "elem", "NodeSet",
    "MeshDomains", "SolidDomain", "MeshData", "NodeData", "Boundary", "bc", "dof", "value",
    "relative", "Loads", "body_load", "force", "nodal_load", "LoadData", "load_controller",
    "interpolate", "points", "pt", "Output", "plotfile", "var",
}
# The SOFA (v23.06) components the export may write.
SOFA_COMPONENTS = {
    "Node", "RequiredPlugin", "DefaultAnimationLoop", "StaticSolver", "SparseLDLSolver",
    "TetrahedronSetTopologyContainer", "MechanicalObject", "MeshMatrixMass", "TetrahedronFEMForceField",
    "TetrahedronHyperelasticityFEMForceField", "FixedConstraint", "ConstantForceField",
}


def run(*args, check=True):
    r = subprocess.run([ARGS.bcid, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError(f"bcid {' '.join(map(str, args))} failed ({r.returncode}):\n{r.stderr}")
    return r


def numbers(text):
    return np.array([float(v) for v in text.replace(",", " ").split()])


class Export(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp()
        examples = os.path.join(ARGS.source, "examples")
        with open(os.path.join(examples, "beam-fixed-both-ends.json")) as f:
            scene = json.load(f)
        scene["mesh"] = os.path.join(examples, "beam.vtu")
        scene["material"]["young_modulus"] = 20000.0
        scene_path = os.path.join(cls.tmp, "truth.json")
        with open(scene_path, "w") as f:
            json.dump(scene, f)
        run("simulate", scene_path, "--out", os.path.join(cls.tmp, "truth"), "-q")
        cls.reg = os.path.join(cls.tmp, "reg")
        run("register", "--source", scene["mesh"], "--target", os.path.join(cls.tmp, "truth", "surface.stl"),
            "--young-modulus", 20000, "--poisson-ratio", 0.45, "--density", 1000, "--gravity", 0, -9.81, 0,
            "--out", cls.reg, "-q")
        cls.registered = meshio.read(os.path.join(cls.reg, "registered.vtu"))
        cls.rest = cls.registered.points - cls.registered.point_data["displacement"]
        cls.force = cls.registered.point_data["constraint_force"]
        cls.loaded = np.flatnonzero(np.linalg.norm(cls.force, axis=1) > 0)
        cls.size = np.linalg.norm(np.ptp(cls.registered.points, axis=0))
        with open(os.path.join(cls.reg, "boundary_conditions.json")) as f:
            cls.bc = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def export(self, fmt, name):
        path = os.path.join(self.tmp, name)
        summary = path + ".summary.json"
        run("export", self.reg, "--format", fmt, "-o", path, "--summary", summary, "-q")
        with open(summary) as f:
            s = json.load(f)
        self.assertEqual(s["format"], fmt)
        self.assertEqual(s["loaded_nodes"], len(self.loaded))
        return path, s

    def simulate(self, scene, out):
        run("simulate", scene, "--out", out, "-q")
        return meshio.read(os.path.join(out, "deformed.vtu"))

    def test_the_exported_scene_reproduces_the_registered_configuration(self):
        path, s = self.export("scene", "scene.json")
        with open(path) as f:
            scene = json.load(f)
        self.assertEqual(scene["gravity"], [0.0, -9.81, 0.0])
        self.assertEqual(len(scene["fixed"]), 1)
        self.assertEqual(len(scene["fixed"][0]["nodes"]), 3)
        mesh = meshio.read(os.path.join(self.tmp, scene["mesh"]))
        np.testing.assert_allclose(mesh.points, self.rest, atol=1e-15)
        out = self.simulate(path, os.path.join(self.tmp, "loop"))
        err = np.linalg.norm(out.points - self.registered.points, axis=1).max()
        self.assertLess(err, 1e-6 * self.size)
        # The held nodes carry nothing: the exported forces and gravity balance.
        weight = 1000.0 * 6e-6 * 9.81
        self.assertLess(np.linalg.norm(out.point_data["constraint_force"], axis=1).max(), 1e-9 * weight)
        # A control that can fail: forces off by 1 % do not hold the beam there.
        scene["nodal_forces"]["forces"] = (1.01 * np.array(scene["nodal_forces"]["forces"])).tolist()
        wrong = os.path.join(self.tmp, "wrong.json")
        with open(wrong, "w") as f:
            json.dump(scene, f)
        off = self.simulate(wrong, os.path.join(self.tmp, "wrong"))
        self.assertGreater(np.linalg.norm(off.points - self.registered.points, axis=1).max(), 1e-4 * self.size)

    def test_the_sofa_scene_parses_and_holds_the_model(self):
        path, _ = self.export("sofa", "organ.scn")
        root = ET.parse(path).getroot()
        self.assertEqual(root.tag, "Node")
        tags = {e.tag for e in root.iter()}
        self.assertLessEqual(tags, SOFA_COMPONENTS)
        np.testing.assert_allclose(numbers(root.get("gravity")), [0.0, -9.81, 0.0])
        mo = root.find(".//MechanicalObject")
        np.testing.assert_allclose(numbers(mo.get("rest_position")).reshape(-1, 3), self.rest, atol=1e-15)
        np.testing.assert_allclose(numbers(mo.get("position")).reshape(-1, 3), self.registered.points, atol=1e-15)
        tets = numbers(root.find(".//TetrahedronSetTopologyContainer").get("tetrahedra")).astype(int).reshape(-1, 4)
        np.testing.assert_array_equal(tets, self.registered.cells_dict["tetra"])
        fem = root.find(".//TetrahedronFEMForceField")
        self.assertEqual(fem.get("method"), "large")
        self.assertEqual(float(fem.get("youngModulus")), 20000.0)
        self.assertEqual(float(fem.get("poissonRatio")), 0.45)
        self.assertEqual(float(root.find(".//MeshMatrixMass").get("massDensity")), 1000.0)
        self.assertEqual(len(numbers(root.find(".//FixedConstraint").get("indices"))), 3)
        cff = root.find(".//ConstantForceField")
        idx = numbers(cff.get("indices")).astype(int)
        np.testing.assert_array_equal(idx, self.loaded)
        np.testing.assert_allclose(numbers(cff.get("forces")).reshape(-1, 3), self.force[self.loaded], rtol=1e-15)

    def test_the_febio_model_parses_with_its_formats_names(self):
        path, s = self.export("febio", "organ.feb")
        root = ET.parse(path).getroot()
        self.assertEqual((root.tag, root.get("version")), ("febio_spec", "4.0"))
        self.assertLessEqual({e.tag for e in root.iter()}, FEBIO_NAMES)
        nodes = root.findall("./Mesh/Nodes/node")
        self.assertEqual([int(n.get("id")) for n in nodes], list(range(1, len(self.rest) + 1)))
        np.testing.assert_allclose(np.array([numbers(n.text) for n in nodes]), self.rest, atol=1e-15)
        elems = root.findall("./Mesh/Elements/elem")
        self.assertEqual(root.find("./Mesh/Elements").get("type"), "tet4")
        np.testing.assert_array_equal(np.array([numbers(e.text) for e in elems]).astype(int) - 1,
                                      self.registered.cells_dict["tetra"])
        sets = {n.get("name"): numbers(n.text).astype(int) - 1 for n in root.findall("./Mesh/NodeSet")}
        np.testing.assert_array_equal(sets["loaded"], self.loaded)
        data = root.find("./MeshData/NodeData")
        self.assertEqual((data.get("node_set"), data.get("data_type")), ("loaded", "vec3"))
        values = np.array([numbers(n.text) for n in data.findall("node")])
        np.testing.assert_allclose(values, self.force[self.loaded], rtol=1e-15)
        load = root.find("./Loads/nodal_load")
        self.assertEqual((load.get("type"), load.get("node_set")), ("nodal_force", "loaded"))
        self.assertEqual((load.find("value").get("type"), load.find("value").text), ("map", data.get("name")))
        # FEBio's body force enters as minus the acceleration.
        np.testing.assert_allclose(numbers(root.find("./Loads/body_load/force").text), [0.0, 9.81, 0.0])
        # Each held node's three displacements are prescribed to where the registration put it.
        bcs = root.findall("./Boundary/bc")
        self.assertEqual(len(bcs), 9)
        for bc in bcs:
            self.assertEqual(bc.get("type"), "prescribed displacement")
            node = sets[bc.get("node_set")][0]
            axis = "xyz".index(bc.find("dof").text)
            self.assertAlmostEqual(float(bc.find("value").text),
                                   self.registered.points[node, axis] - self.rest[node, axis], delta=1e-15)
        self.assertEqual(sorted({int(sets[bc.get("node_set")][0]) for bc in bcs}), sorted(s["held_nodes"]))
        mat = root.find("./Material/material")
        self.assertEqual(mat.get("type"), "isotropic elastic")
        self.assertEqual(float(mat.find("E").text), 20000.0)

    def test_the_csv_table_has_every_loaded_node(self):
        path, _ = self.export("csv", "forces.csv")
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([int(r["node"]) for r in rows], self.loaded.tolist())
        f = np.array([[float(r[f"force_{a}_N"]) for a in "xyz"] for r in rows])
        np.testing.assert_allclose(f, self.force[self.loaded], rtol=1e-15)
        x = np.array([[float(r[f"{a}_m"]) for a in "xyz"] for r in rows])
        np.testing.assert_allclose(x, self.registered.points[self.loaded], rtol=1e-15)
        region_of = {v: g for g, reg in enumerate(self.bc["regions"]) for v in reg["node_ids"]}
        for r in rows:
            g = region_of.get(int(r["node"]), -1)
            self.assertEqual(int(r["region"]), g)
            self.assertEqual(r["region_kind"], "none" if g < 0 else self.bc["regions"][g]["kind"])
        self.assertGreater(sum(int(r["region"]) >= 0 for r in rows), 0)

    def test_bad_input_is_refused(self):
        out = os.path.join(self.tmp, "bad.csv")
        r = run("export", os.path.join(self.tmp, "missing"), "--format", "csv", "-o", out, check=False)
        self.assertEqual(r.returncode, 1)
        self.assertIn("summary.json", r.stderr)
        r = run("export", self.reg, "--format", "abaqus", "-o", out, check=False)
        self.assertEqual(r.returncode, 1)
        # A registration that did not converge identified nothing.
        bad = os.path.join(self.tmp, "unconverged")
        shutil.copytree(self.reg, bad)
        with open(os.path.join(bad, "summary.json")) as f:
            summary = json.load(f)
        summary["converged"] = False
        with open(os.path.join(bad, "summary.json"), "w") as f:
            json.dump(summary, f)
        r = run("export", bad, "--format", "scene", "-o", out, check=False)
        self.assertEqual(r.returncode, 1)
        self.assertIn("did not converge", r.stderr)
        # A region naming a node the mesh does not have.
        summary["converged"] = True
        with open(os.path.join(bad, "summary.json"), "w") as f:
            json.dump(summary, f)
        bc = json.loads(json.dumps(self.bc))
        bc["regions"][0]["node_ids"].append(10 ** 6)
        with open(os.path.join(bad, "boundary_conditions.json"), "w") as f:
            json.dump(bc, f)
        r = run("export", bad, "--format", "csv", "-o", out, check=False)
        self.assertEqual(r.returncode, 1)
        self.assertIn("boundary_conditions.json", r.stderr)
        self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
