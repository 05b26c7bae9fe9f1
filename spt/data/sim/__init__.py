"""First-person views of navigation maps, from a simulator: one interface, two backends.

``pybullet`` (the default, embedded): every map becomes a 3-D scene of boxes rendered on the CPU.
``habitat``: a user's own Habitat scene (Gibson, HM3D) cut into cells, where ``habitat_sim`` imports.

    from spt.data.sim import Camera, make_simulator
    sim = make_simulator("pybullet", Camera(image_size=32))
    views = sim.render(obstacles, seed=0)     # Views: rgb, depth, poses of every free cell x 4 headings
"""
from __future__ import annotations

from spt.errors import SPTError
from spt.data.sim.base import BACKENDS, HEADINGS, Camera, Simulator, Views  # noqa: F401


def make_simulator(backend: str = "pybullet", camera: Camera | None = None, **options) -> Simulator:
    """A simulator by backend name; ``options`` go to the backend (``habitat`` takes ``scene=``)."""
    if backend == "pybullet":
        from spt.data.sim.pybullet_backend import PyBulletSimulator  # the renderer loads only when views are rendered
        return PyBulletSimulator(camera, **options)
    if backend == "habitat":
        from spt.data.sim.habitat_backend import HabitatSimulator  # optional: habitat-sim where it is installed
        return HabitatSimulator(camera, **options)
    raise SPTError(f"unknown simulator backend {backend!r}; choose one of {', '.join(BACKENDS)}")
