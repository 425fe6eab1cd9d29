"""The SOFA data of ../shared/data as the CLI suites use it (test_cli.py, test_outputs.py)."""
import os

import numpy as np


def sofa_liver_vtu(test, source, directory):
    """The coarse SOFA liver (shared/data, in cm) as a .vtu in directory, so that a build without
    Gmsh (the permissive one) runs the test too; skips the test if the data is absent. The file is
    Gmsh's version-1 format ($NOD, $ELM: number, type, two tags, node count, nodes; type 4 is a
    tetrahedron), which meshio does not read."""
    msh = os.path.abspath(os.path.join(source, "..", "shared", "data", "sofa", "liver.msh"))
    if not os.path.exists(msh):
        test.skipTest(f"{msh}: not found")
    with open(msh) as f:
        lines = f.read().split("\n")
    start = lines.index("$NOD")
    count = int(lines[start + 1])
    ids, points = [], []
    for line in lines[start + 2:start + 2 + count]:
        fields = line.split()
        ids.append(int(fields[0]))
        points.append([float(v) for v in fields[1:4]])
    index = {n: i for i, n in enumerate(ids)}
    start = lines.index("$ELM")
    tets = [[index[int(v)] for v in line.split()[5:9]]
            for line in lines[start + 2:start + 2 + int(lines[start + 1])] if line.split()[1] == "4"]
    import meshio  # only here: the suites without this test need no meshio
    path = os.path.join(directory, "liver.vtu")
    meshio.write(path, meshio.Mesh(np.array(points), [("tetra", np.array(tets))]))
    return path
