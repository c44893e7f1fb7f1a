#!/usr/bin/env python3
"""The Floquet step of tiltsweep side by side with the same algorithm in NumPy/SciPy.

For each aircraft (modal 19 states, modal + Peters-He 33, beam 73, beam + Peters-He 87) at
alpha_p = 30 deg, V/(Omega R) = 0.4:

1. `tiltsweep linearize --export` writes the A(psi) samples (JSON);
2. the `floquet_step` bench binary in its timing mode runs tiltsweep's full Floquet step on
   that file (period average and its modes, Magnus-6 monodromy with the recorded trajectory
   at the step count tiltsweep's accuracy control chooses, eigen-analysis, frequency
   resolution) and prints its time and exponents;
3. this script runs the same step with the same step count in NumPy/SciPy: trigonometric
   interpolation of the samples as one matrix product, the same power-of-two balancing of the
   period-averaged |A|, Magnus 6 (Blanes-Casas-Ros) with scipy.linalg.expm, numpy.linalg.eig,
   the eigenvalues of A_0 as seeds and numpy.fft over the trajectory for the harmonics;
4. it checks that the characteristic exponents agree to 1e-9 (1/s, relative to max(1, |eta|),
   for every multiplier above 1e-6 of the largest) and prints both times and the ratio.

Not part of CI. Needs `pip install numpy scipy` and a release build (`cargo build --release`
and `cargo bench --no-run --bench floquet_step`). Run from the repository root:

    python3 benches/scipy_floquet.py [--repeats 10] [--threads 1]

NumPy's BLAS is limited to one thread by default (as tiltsweep runs one point per core); pass
--threads to change that.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

CASES = [
    ("modal", "assets/aircraft/baseline.toml", None),
    ("modal_peters_he", "assets/aircraft/baseline.toml", "peters_he"),
    ("beam", "assets/aircraft/baseline_beam.toml", None),
    ("beam_peters_he", "assets/aircraft/baseline_beam.toml", "peters_he"),
]
TILT, SPEED = 30.0, 0.4


def bench_binary():
    """Builds (if needed) and locates the floquet_step bench executable."""
    out = subprocess.run(
        ["cargo", "bench", "--no-run", "--bench", "floquet_step", "--message-format", "json"],
        check=True, capture_output=True, text=True,
    ).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get("reason") == "compiler-artifact" and msg["target"]["name"] == "floquet_step":
            if msg.get("executable"):
                return msg["executable"]
    sys.exit("floquet_step bench executable not found")


def interpolation_weights(count, times, period):
    """w_k(t) of the trigonometric interpolant through `count` equally spaced samples."""
    import numpy as np
    k = np.arange(count)[:, None]
    x = 2 * np.pi * (times[None, :] / period - k / count)
    h = np.arange(1, (count - 1) // 2 + 1)[None, None, :]
    s = 1 + 2 * np.cos(h * x[:, :, None]).sum(axis=2)
    if count % 2 == 0:
        s = s + np.cos(count / 2 * x)
    return s / count


def balancing_scale(m):
    """Parlett-Reinsch balancing with radix 2, without permutations (as tiltsweep)."""
    import numpy as np
    n = m.shape[0]
    d = np.ones(n)
    for _ in range(100):
        changed = False
        for i in range(n):
            mask = np.arange(n) != i
            c = float(np.sum(np.abs(m[mask, i]) * d[i] / d[mask]))
            r = float(np.sum(np.abs(m[i, mask]) * d[mask] / d[i]))
            if c == 0.0 or r == 0.0:
                continue
            s, f, g = c + r, 1.0, r / 2
            while c < g and f < 1e150:
                f *= 2
                c *= 4
            g = r * 2
            while c >= g and f > 1e-150:
                f /= 2
                c /= 4
            if (c + r) / f < 0.95 * s:
                d[i] *= f
                changed = True
        if not changed:
            break
    return d


def floquet_step(samples, period, steps):
    """Monodromy (Magnus 6), trajectory, eigen-analysis and harmonic resolution."""
    import numpy as np
    import scipy.linalg as sl
    count, n, _ = samples.shape
    stacked = samples.reshape(count, n * n)
    average = stacked.mean(axis=0).reshape(n, n)
    magnitude = np.abs(stacked).mean(axis=0).reshape(n, n)
    d = balancing_scale(magnitude)
    ratio = d[None, :] / d[:, None]
    h = period / steps
    nodes = np.array([0.5 - np.sqrt(15) / 10, 0.5, 0.5 + np.sqrt(15) / 10])
    times = ((np.arange(steps)[:, None] + nodes[None, :]) * h).ravel()
    values = (interpolation_weights(count, times, period).T @ stacked).reshape(steps, 3, n, n)
    c2, c3 = np.sqrt(15) / 3 * h, 10 / 3 * h
    phi = np.eye(n)
    trajectory = [phi.copy()]
    for k in range(steps):
        g1, g2, g3 = (values[k, q] * ratio for q in range(3))
        a1, a2, a3 = h * g2, c2 * (g3 - g1), c3 * (g3 - 2 * g2 + g1)
        comm1 = a1 @ a2 - a2 @ a1
        stage = 2 * a3 + comm1
        comm2 = -(a1 @ stage - stage @ a1) / 60
        x, y = -20 * a1 - a3 + comm1, a2 + comm2
        omega = a1 + a3 / 12 + (x @ y - y @ x) / 240
        phi = sl.expm(omega) @ phi
        trajectory.append(phi / ratio)
    monodromy = phi / ratio
    values_phi, vectors = np.linalg.eig(monodromy)
    seeds, seed_vectors = np.linalg.eig(average)
    # Harmonic content: p_j(t_k) = exp(-eta_j t_k) Phi(t_k) v_j, FFT over k.
    eta = np.log(values_phi.astype(complex)) / period
    tk = period * np.arange(steps) / steps
    traj = np.array(trajectory[:steps])
    p = np.einsum("kab,bj->kaj", traj, vectors) * np.exp(-np.outer(tk, eta))[:, None, :]
    energy = (np.abs(np.fft.fft(p, axis=0)) ** 2).sum(axis=1)  # (bins, modes)
    spacing = 2 * np.pi / period
    frequencies = []
    for j in range(n):
        m = np.round((seeds.imag - eta[j].imag) / spacing)
        dist = np.abs(seeds - (eta[j] + 1j * m * spacing)) / spacing
        best_bin = int(np.argmax(energy[:, j]))
        i = int(np.argmin(dist))
        if dist[i] <= 0.25 and (m[i] - best_bin) % steps == 0:
            harmonic = m[i]
        else:
            harmonic = best_bin if best_bin <= steps // 2 else best_bin - steps
        frequencies.append(abs(eta[j].imag + harmonic * spacing))
    return values_phi, np.array(frequencies)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--tiltsweep", default="target/release/tiltsweep")
    args = parser.parse_args()
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = str(args.threads)
    import numpy as np  # after the thread settings

    binary = bench_binary()
    print(f"{'case':<16} {'n':>3} {'steps':>5} {'tiltsweep ms':>13} {'SciPy ms':>10} "
          f"{'ratio':>6} {'CPU ms ours':>12} {'CPU ms SciPy':>13} {'ratio':>6} {'max |d eta|':>12}")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        for name, aircraft, inflow in CASES:
            export = os.path.join(tmp, f"{name}.json")
            cmd = [args.tiltsweep, "linearize", "--aircraft", aircraft, "--tilt", str(TILT),
                   "--speed", str(SPEED), "--export", export]
            if inflow:
                cmd += ["--inflow", inflow]
            subprocess.run(cmd, check=True, capture_output=True)
            with open(export) as f:
                data = json.load(f)
            samples = np.array(data["A"], dtype=float)
            period = float(data["period_psi"])
            omega = float(data["rotor_speed_rad_s"])
            ours = json.loads(subprocess.run(
                [binary, "--export", export, "--repeats", str(args.repeats)],
                check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1])
            steps = int(ours["steps"])
            times, cpu = [], []
            for _ in range(args.repeats):
                start, start_cpu = time.perf_counter(), time.thread_time()
                multipliers, _ = floquet_step(samples, period, steps)
                times.append(time.perf_counter() - start)
                cpu.append(time.thread_time() - start_cpu)
            scipy_s, scipy_cpu = min(times), min(cpu)
            ours_cpu = ours.get("best_cpu_s") or ours["best_s"]
            # Exponents in 1/s, every multiplier above 1e-6 of the largest.
            ours_eta = np.array([complex(re, im) for re, im in ours["exponents_per_rev"]]) * omega
            ours_lambda = np.exp(ours_eta / omega * period)
            theirs_eta = np.log(multipliers.astype(complex)) / period * omega
            keep = np.abs(multipliers) >= 1e-6 * np.abs(multipliers).max()
            worst = 0.0
            for lam, eta in zip(multipliers[keep], theirs_eta[keep]):
                j = int(np.argmin(np.abs(ours_lambda - lam)))
                worst = max(worst, abs(ours_eta[j] - eta) / max(1.0, abs(eta)))
            ok = worst <= 1e-9
            failed |= not ok
            print(f"{name:<16} {samples.shape[1]:>3} {steps:>5} {ours['best_s'] * 1e3:>13.2f} "
                  f"{scipy_s * 1e3:>10.2f} {scipy_s / ours['best_s']:>6.2f} "
                  f"{ours_cpu * 1e3:>12.2f} {scipy_cpu * 1e3:>13.2f} {scipy_cpu / ours_cpu:>6.2f} "
                  f"{worst:>12.2e}{'' if ok else '  EXPONENTS DIFFER'}")
    print("times: best of the repeats, wall clock and the thread's CPU time (the fairer one on "
          "a shared machine); ratio = SciPy / tiltsweep; exponents compared in 1/s relative to "
          "max(1, |eta|)")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
