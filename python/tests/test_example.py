"""The package's documented example (python/examples/campaign.py) runs as written: it plans,
builds the FMUs, simulates, sweeps and draws its figure."""
import os
import subprocess
import sys

from package_testing import REPO


def test_the_notebook_style_example_runs(tmp_path):
    env = dict(os.environ, QUADLOAD_EXAMPLE_OUT=str(tmp_path))
    done = subprocess.run([sys.executable, str(REPO / "python" / "examples" / "campaign.py")],
                          capture_output=True, text=True, env=env, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "mpc load x1.5:" in done.stdout
    assert (tmp_path / "campaign.png").stat().st_size > 10_000
    assert (tmp_path / "sweep" / "results.parquet").is_file()
