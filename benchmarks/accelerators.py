"""Batched dynamics for learning and accelerators: states per second of the Panda's M and inverse
dynamics in batches of 10^3 .. 10^6 states, for rrpgen's C SIMD batch, its JAX package (jit + vmap)
and its PyTorch package (eager and torch.compile), beside adam's JAX functions on the same URDF.

Every variant computes from ``examples/panda.urdf`` with the fingers locked (the arm's 7 joints):
rrpgen builds its C module, ``--target jax`` and ``--target torch`` packages from it, and adam
(ami-iit's ``adam-robotics``, where it imports) reads the same file with its own parser, the
fingers made fixed joints at 0 (adam 0.5 fails on a prismatic joint outside its joint list); adam's
mass matrix is the joint block of its floating-base one at the identity base pose, its inverse
dynamics M qdd + h + damping qd with h its bias force at zero base velocity, under rrpgen's and
Pinocchio's gravity (9.81 m/s²; adam's default is 9.80665).  adam 0.5 runs on jax <= 0.6 only (a
newer jax fails in its arrays), so that comparison runs in an environment of its own:
``pip install -e '.[jax,torch]' 'jax==0.6.0' 'jaxlib==0.6.0' adam-robotics``.  Each variant's
results are checked against the C module's (the largest relative difference is printed), then
timed: the median of ``--repeat`` calls, on inputs already on the device, synchronised after each
call (``block_until_ready``, ``torch.cuda.synchronize``).  The first call's time (jit or torch.compile
compile, then one run) is reported apart, per kernel, at the smallest batch.

The C batch runs on the CPU with the module's default threads; JAX and PyTorch run on
``--device`` (``cpu``, ``cuda``, or ``auto``: CUDA if torch or JAX sees a GPU, else the CPU).  A
framework that is not installed, or a device it lacks, is reported as skipped; the script never
fails for want of either.  PyTorch eager keeps every temporary of a kernel alive until it returns,
so it is skipped above ``--eager-max`` states (default 10^5; about 1 GB a 10^5 batch of the Panda's
inverse dynamics).

    python benchmarks/accelerators.py                    # CPU (or CUDA where present), 10^3 .. 10^6
    python benchmarks/accelerators.py --device cuda      # the GPU path
    python benchmarks/accelerators.py --quick            # a smoke test: 10^3 and 10^4, few calls
    python benchmarks/accelerators.py --xla-multi-output-fusion   # XLA's CPU multi-output fusion on
    python benchmarks/accelerators.py --derivatives      # also dqdd/dq, dqdd/dqd, dqdd/dtau

With ``--derivatives`` every package is built with its derivative kernels, and a third table times
the derivatives of forward dynamics, (dqdd/dq, dqdd/dqd, M^-1) of each state: the C module's, the
JAX and PyTorch packages' ``forward_dynamics_derivatives`` (the same kernel), and the frameworks'
own differentiation of ``forward_dynamics``: ``jax.jacfwd`` (under jit and vmap) and
``torch.func.jacrev`` (under ``torch.func.vmap``, eager).

Prints one table per kernel: states per second of each variant and each as a ratio to the C SIMD
batch (higher is faster), then the first-call times.  Timings are never asserted.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
URDF = ROOT / "examples" / "panda.urdf"
JOINTS = [f"panda_joint{k}" for k in range(1, 8)]
LOCKED = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}
KERNELS = ("M", "inverse_dynamics")
DERIVATIVES = "forward_dynamics_derivatives"
MULTI_OUTPUT = "--xla_backend_extra_options=xla_cpu_use_multi_output_fusion"
"""XLA's CPU option that fuses the loops of several outputs that share their operands (off by
default): a kernel's temporaries are then computed once for all its entries, not once an entry."""


def states(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, qd, qdd of ``count`` random Panda states (uniform in [-1, 1]^7 each)."""
    rng = np.random.default_rng(seed)
    return tuple(rng.uniform(-1.0, 1.0, (count, 7)) for _ in range(3))


def median_time(call, repeat: int) -> float:
    """Median wall time of ``call()`` (which synchronises its device) over ``repeat`` calls."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def relative_error(value, reference: np.ndarray) -> float:
    """max |value - reference| / max |reference|."""
    return float(np.max(np.abs(np.asarray(value) - reference)) / np.max(np.abs(reference)))


class Variant:
    """One way of evaluating the kernels: ``prepare(arrays)`` puts inputs on its device,
    ``function(kernel)`` gives a callable on them that returns a synchronised result."""

    label = ""
    kernels = (*KERNELS, DERIVATIVES)

    def prepare(self, arrays):
        return arrays

    def function(self, kernel: str):
        raise NotImplementedError


class CBatch(Variant):
    label = "C SIMD batch"

    def __init__(self, module):
        self.module = module

    def function(self, kernel):
        return getattr(self.module, kernel)


class JaxJit(Variant):
    label = "JAX jit+vmap"

    def __init__(self, package, device):
        import jax

        self.jax, self.package, self.device = jax, package, device

    def prepare(self, arrays):
        return tuple(self.jax.device_put(a, self.device) for a in arrays)

    def function(self, kernel):
        compiled = self.jax.jit(self.jax.vmap(getattr(self.package, kernel)))
        return lambda *args: self.jax.block_until_ready(compiled(*args))


class JaxJacobian(JaxJit):
    label = "JAX jacfwd"
    kernels = (DERIVATIVES,)

    def function(self, kernel):
        jax = self.jax
        compiled = jax.jit(jax.vmap(jax.jacfwd(self.package.forward_dynamics, argnums=(0, 1, 2))))
        return lambda *args: jax.block_until_ready(compiled(*args))


class Torch(Variant):
    def __init__(self, package, device, compiled: bool):
        import torch

        self.torch, self.package, self.device, self.compiled = torch, package, device, compiled
        self.label = "torch.compile" if compiled else "torch eager"

    def prepare(self, arrays):
        return tuple(self.torch.as_tensor(a, device=self.device) for a in arrays)

    def function(self, kernel):
        function = getattr(self.package, kernel)
        if self.compiled:
            function = self.torch.compile(function, dynamic=False)

        def call(*args):
            with self.torch.no_grad():
                result = function(*args)
            if self.device.startswith("cuda"):
                self.torch.cuda.synchronize()
            return result

        return call


class TorchJacobian(Torch):
    label = "torch.func.jacrev"
    kernels = (DERIVATIVES,)

    def __init__(self, package, device):
        super().__init__(package, device, compiled=False)
        self.label = TorchJacobian.label

    def function(self, kernel):
        func = self.torch.func
        jacobian = func.vmap(func.jacrev(self.package.forward_dynamics, argnums=(0, 1, 2)))

        def call(*args):
            result = jacobian(*args)
            if self.device.startswith("cuda"):
                self.torch.cuda.synchronize()
            return result

        return call


class Adam(Variant):
    label = "adam (JAX)"
    kernels = KERNELS

    def __init__(self, device, folder: Path):
        import jax
        import jax.numpy as jnp
        from adam.jax import KinDynComputations

        if tuple(int(part) for part in jax.__version__.split(".")[:2]) > (0, 6):
            raise RuntimeError(f"adam 0.5 runs on jax <= 0.6, this is jax {jax.__version__}")
        self.jax, self.jnp, self.device = jax, jnp, device
        gravity = jnp.array([0, 0, -9.81, 0, 0, 0])
        self.dynamics = KinDynComputations(str(fixed_fingers(folder)), JOINTS, gravity=gravity)

    def prepare(self, arrays):
        return tuple(self.jax.device_put(a, self.device) for a in arrays)

    def function(self, kernel):
        jax, jnp, dynamics = self.jax, self.jnp, self.dynamics
        base, zero, damping = jnp.eye(4), jnp.zeros(6), jnp.asarray(joint_damping())

        def mass(q):
            return dynamics.mass_matrix(base, q)[6:, 6:]

        def inverse(q, qd, qdd):
            return mass(q) @ qdd + dynamics.bias_force(base, q, zero, qd)[6:] + damping * qd

        compiled = jax.jit(jax.vmap(mass if kernel == "M" else inverse))
        return lambda *args: jax.block_until_ready(compiled(*args))


def joint_damping() -> list[float]:
    """The viscous damping of each of ``JOINTS`` in the URDF (rrpgen's τ has it; adam's bias does not)."""
    joints = {joint.get("name"): joint for joint in ElementTree.parse(URDF).getroot().iter("joint")}
    return [float(joints[name].find("dynamics").get("damping", 0.0)) for name in JOINTS]


def fixed_fingers(folder: Path) -> Path:
    """A copy of the URDF whose locked finger joints are fixed joints (at 0, where they are locked:
    the same model).  adam 0.5 fails on a prismatic joint even when it is not among its joints."""
    text = URDF.read_text()
    for joint in LOCKED:
        text, found = re.subn(rf'(<joint name="{joint}" type=")prismatic(")', r"\1fixed\2", text)
        assert found == 1, joint
    path = folder / "panda_fixed_fingers.urdf"
    path.write_text(text)
    return path


def pick_device(requested: str) -> tuple[str, list[str]]:
    """The device name for JAX and torch, and notes on what was not found."""
    if requested == "cpu":
        return "cpu", []
    found = []
    try:
        import torch

        if torch.cuda.is_available():
            found.append("torch")
    except ImportError:
        pass
    try:
        import jax

        if any(d.platform == "gpu" for d in jax.devices()):
            found.append("jax")
    except (ImportError, RuntimeError):
        pass
    if found:
        return "cuda", []
    if requested == "cuda":
        return "cpu", ["no CUDA device is visible to torch or JAX: the frameworks ran on the CPU"]
    return "cpu", []


def variants(module, folder: Path, device: str, notes: list[str], derivatives: bool) -> list[Variant]:
    """Every variant that can run here (with ``derivatives``, those of forward dynamics too); what
    cannot is said in ``notes``."""
    import rrpgen

    found: list[Variant] = [CBatch(module)]
    try:
        import jax

        jax.config.update("jax_enable_x64", True)
        package = rrpgen.build_jax(URDF, out=folder, lock=LOCKED, derivatives=derivatives)
        target = next((d for d in jax.devices() if d.platform == ("gpu" if device == "cuda" else "cpu")),
                      jax.devices()[0])
        found += [JaxJit(package, target), *[JaxJacobian(package, target)] * derivatives]
        try:
            found.append(Adam(target, folder))
        except ImportError:
            notes.append("adam: not installed (pip install adam-robotics) or not importable; skipped")
        except RuntimeError as error:
            notes.append(f"adam: {error}; skipped")
        except Exception as error:  # adam's URDF parser or JAX port failing on this file
            notes.append(f"adam: could not load {URDF.name}: {type(error).__name__}: {error}; skipped")
    except ImportError:
        notes.append("JAX: not installed (pip install '.[jax]'); skipped")
    try:
        import torch  # noqa: F401

        package = rrpgen.build_torch(URDF, out=folder, lock=LOCKED, derivatives=derivatives)
        found += [Torch(package, device, compiled=False), Torch(package, device, compiled=True),
                  *[TorchJacobian(package, device)] * derivatives]
    except ImportError:
        notes.append("PyTorch: not installed (pip install '.[torch]'); skipped")
    return found


def flat(result) -> np.ndarray:
    """A result (an array or tensor, or a tuple of them: the derivatives) as one (states, k) numpy array."""
    parts = result if isinstance(result, tuple) else (result,)
    arrays = [part.cpu().numpy() if hasattr(part, "cpu") else np.asarray(part) for part in parts]
    return np.concatenate([array.reshape(len(array), -1) for array in arrays], axis=1)


def measure(found: list[Variant], kernels: tuple[str, ...], sizes: list[int], repeat: int,
            eager_max: int) -> tuple[dict, dict, dict]:
    """States per second {(kernel, label, size)}, first-call seconds {(kernel, label)} and the
    largest relative difference from the C module {(kernel, label)}."""
    rates, first, errors = {}, {}, {}
    reference = found[0]
    for kernel in kernels:
        for variant in (variant for variant in found if kernel in variant.kernels):
            try:
                function = variant.function(kernel)
            except Exception as error:  # a framework failing to trace or compile: reported, not fatal
                first[kernel, variant.label] = f"failed: {type(error).__name__}"
                continue
            for size in sizes:
                if isinstance(variant, Torch) and not variant.compiled and size > eager_max:
                    continue
                arrays = states(size)
                inputs = arrays[:1] if kernel == "M" else arrays
                expected = flat(reference.function(kernel)(*inputs))
                placed = variant.prepare(inputs)
                start = time.perf_counter()
                try:
                    result = function(*placed)
                except Exception as error:
                    first[kernel, variant.label] = f"failed: {type(error).__name__}"
                    break
                if size == sizes[0]:
                    first[kernel, variant.label] = time.perf_counter() - start
                errors[kernel, variant.label] = max(errors.get((kernel, variant.label), 0.0),
                                                    relative_error(flat(result), expected))
                rates[kernel, variant.label, size] = size / median_time(lambda: function(*placed), repeat)
    return rates, first, errors


def report(found: list[Variant], kernels: tuple[str, ...], sizes: list[int], rates: dict, first: dict,
           errors: dict, device: str) -> str:
    lines = []
    for kernel in kernels:
        labels = [v.label for v in found if kernel in v.kernels]
        lines.append(f"\n{kernel}: states per second (ratio to the C SIMD batch); frameworks on {device}")
        header = f"  {'states':>9}" + "".join(f"  {label:>24}" for label in labels)
        lines.append(header)
        for size in sizes:
            base = rates.get((kernel, labels[0], size))
            row = f"  {size:>9,}"
            for label in labels:
                rate = rates.get((kernel, label, size))
                row += f"  {'-':>24}" if rate is None else f"  {rate:>13,.0f} ({rate / base:5.2f}x)"
            lines.append(row)
        lines.append(f"  largest relative difference from the C module: "
                     + ", ".join(f"{label} {errors[kernel, label]:.1e}" for label in labels[1:]
                                 if (kernel, label) in errors))
    lines.append(f"\nfirst call at {sizes[0]:,} states (trace and compile, then one run), seconds:")
    for kernel in kernels:
        cells = []
        for label in [v.label for v in found[1:] if kernel in v.kernels]:
            value = first.get((kernel, label))
            cells.append(f"{label} {value:.2f}" if isinstance(value, float) else f"{label} {value or '-'}")
        lines.append(f"  {kernel}: " + ", ".join(cells))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", choices=("auto", "cpu", "cuda"), default="auto",
                        help="where JAX and PyTorch run (default: CUDA if present, else the CPU)")
    parser.add_argument("--sizes", type=int, nargs="+", default=[10**3, 10**4, 10**5, 10**6],
                        help="batch sizes (default 10^3 10^4 10^5 10^6)")
    parser.add_argument("--repeat", type=int, default=5, help="timed calls per cell (median; default 5)")
    parser.add_argument("--eager-max", type=int, default=10**5,
                        help="largest batch for PyTorch eager (default 10^5)")
    parser.add_argument("--quick", action="store_true", help="a smoke test: batches of 10^3 and 10^4, 2 calls")
    parser.add_argument("--derivatives", action="store_true",
                        help="also the derivatives of forward dynamics: the kernels and the frameworks' own")
    parser.add_argument("--xla-multi-output-fusion", action="store_true",
                        help=f"XLA on a CPU fuses a kernel's outputs into shared loops ({MULTI_OUTPUT} in XLA_FLAGS, "
                             "set before JAX starts)")
    args = parser.parse_args(argv)
    if args.quick:
        args.sizes, args.repeat = [10**3, 10**4], 2
    if args.xla_multi_output_fusion:
        os.environ["XLA_FLAGS"] = f"{os.environ.get('XLA_FLAGS', '')} {MULTI_OUTPUT}".strip()

    import rrpgen

    device, notes = pick_device(args.device)
    module = rrpgen.build(URDF, lock=LOCKED, derivatives=args.derivatives)
    kernels = (*KERNELS, DERIVATIVES) if args.derivatives else KERNELS
    with tempfile.TemporaryDirectory(prefix="rrpgen-accelerators-") as folder:
        found = variants(module, Path(folder), device, notes, args.derivatives)
        rates, first, errors = measure(found, kernels, sorted(args.sizes), args.repeat, args.eager_max)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    flags = f"; XLA_FLAGS={os.environ['XLA_FLAGS']}" if os.environ.get("XLA_FLAGS") else ""
    print(f"Panda (examples/panda.urdf, fingers locked), float64; {cores} CPU cores; "
          f"median of {args.repeat} calls per cell{flags}")
    print(report(found, kernels, sorted(args.sizes), rates, first, errors, device))
    for note in notes:
        print(f"note: {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
