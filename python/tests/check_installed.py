"""The module pip installed into .venv by scripts/setup.sh (run from outside the source tree, without PYTHONPATH):
it imports from site-packages and gives cmtm-bench eval's torque Jacobian. Usage: check_installed.py CMTM_BENCH"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

import cmtm
import cmtm.pinocchio  # noqa: F401  (the pure-Python part is installed too)

assert "site-packages" in cmtm.__file__, f"cmtm imported from {cmtm.__file__}, not from the installed package"
model = cmtm.generate("humanoid")
ws = cmtm.Workspace(model)
ws.compute_derivatives(*cmtm.random_state(model, 3))
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "eval.json")
    subprocess.run([sys.argv[1], "eval", "--model", "humanoid", "--seed", "3", "--quantity", "torque", "--out", out],
                   check=True, capture_output=True)
    e = json.load(open(out))
J = np.hstack([np.array(e["d_q"]), np.array(e["d_dq"]), np.array(e["d_ddq"])])
assert np.abs(ws.torque_jacobian() - J).max() <= 1e-12 * np.abs(J).max()
print(f"installed cmtm {cmtm.__version__} ({cmtm.build_info()['git_revision']}) at {os.path.dirname(cmtm.__file__)}: ok")
