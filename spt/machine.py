"""How fast this machine's cores are now: the probes the trainer records beside every CPU run and the benchmarks
divide by (a CPU-time budget says how long a run took, not how fast its cores were)."""
from __future__ import annotations

import time

import torch


def matmul_gflops(n: int = 1024, reps: int = 10, dtype=torch.float32, clock=time.perf_counter) -> float:
    """Measured GFLOP/s of an n x n matrix product (fp32 by default; bf16 uses AMX where the CPU has it).
    Its random matrices come from a generator of its own, so measuring leaves the global random stream alone."""
    g = torch.Generator().manual_seed(0)
    a, b = torch.randn(n, n, dtype=dtype, generator=g), torch.randn(n, n, dtype=dtype, generator=g)
    a @ b
    t = clock()
    for _ in range(reps):
        a @ b
    return reps * 2 * n ** 3 / max(1e-9, clock() - t) / 1e9


def one_thread_gflops(n: int = 512, reps: int = 20) -> float:
    """The fp32 matmul GFLOP/s of one thread per CPU-second of that thread, now. A run records it at its start
    and at every validation (the median is the run's figure), so runs compared at a CPU-time budget can be checked
    for having had cores of the same speed: CPU time does not say how fast a core was. Timed on the thread's own
    CPU clock, so time the thread spent descheduled does not count (a CPU-time budget does not count it either)."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        return matmul_gflops(n, reps, clock=time.thread_time)
    finally:
        torch.set_num_threads(before)
