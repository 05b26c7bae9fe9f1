"""Make the project's Jupyter kernel (``.venv/share/jupyter/kernels/python3``) log errors only, so executing the
book prints no "Kernel is running over TCP without encryption" warnings or shutdown noise (``make`` runs this
after installing the kernel)."""
import json
import sys
from pathlib import Path

FLAG = "--IPKernelApp.log_level=CRITICAL"


def quiet_kernel(prefix=sys.prefix) -> Path:
    spec = Path(prefix) / "share" / "jupyter" / "kernels" / "python3" / "kernel.json"
    data = json.loads(spec.read_text())
    if FLAG not in data["argv"]:
        data["argv"].append(FLAG)
        spec.write_text(json.dumps(data, indent=1) + "\n")
    return spec


if __name__ == "__main__":
    print(f"quiet kernel: {quiet_kernel()}")
