"""The change of loads (gravity_source): a loaded source registered onto another configuration
identifies the change of the boundary forces (bench/change_of_loads.py makes the cases; the truth
is known). Run with /usr/bin/python3."""
import argparse
import json
import os
import sys
import tempfile
import unittest

ARGS = None


class ChangeOfLoads(unittest.TestCase):
    def test_a_stiff_beam_gives_the_change_of_its_supports(self):
        sys.path.insert(0, os.path.join(ARGS.source, "bench"))
        import change_of_loads
        with tempfile.TemporaryDirectory() as d:
            row = change_of_loads.case(ARGS.bcid, ARGS.source, d, 200000.0)
            with open(os.path.join(d, "registered", "summary.json")) as f:
                summary = json.load(f)
        reg = row["registered"]
        self.assertTrue(reg["converged"])
        # The identified forces balance the change of the weight, m (g_t - g_s) ...
        self.assertLess(reg["balance_rel_error"], 0.02)
        mass = summary["total_weight_N"] / (2 ** 0.5 * 9.81)  # |g_t - g_s| = 9.81 sqrt(2)
        self.assertAlmostEqual(mass, 0.006, delta=0.0001)  # 6 cm^3 of 1000 kg/m^3
        self.assertEqual(summary["gravity_source_m_s2"], [0.0, -9.81, 0.0])
        self.assertEqual(summary["load_gravity_m_s2"], [-9.81, 9.81, 0.0])
        # ... and sit where the supports are: the two fixed ends.
        self.assertGreater(reg["force_near_ends"], 0.9)
        # The approximation alone (forward from the loaded source) is within 2 % here; it grows
        # with the deformation (bench/change_of_loads.py: 39 % at E = 5 kPa).
        self.assertLess(row["forward"]["force_l1_rel_error"], 0.02)


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--bcid", required=True)
    parser.add_argument("--source", required=True)
    ARGS, rest = parser.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
