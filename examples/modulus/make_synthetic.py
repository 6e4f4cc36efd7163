#!/usr/bin/python3
"""Writes a synthetic dynamic-modulus file (not lab data) for `pavedem calibrate modulus`: |E*| and phase angle of
Burger's model E*(omega) = 1 / (1/E1 + 1/(i omega eta1) + 1/(E2 + i omega eta2)) with the constants of one of
Chen, Huang and Shu's mixes (their Table 1, MPa and MPa s; docs/contact-laws.md), taken to hold at the reference
temperature, at the temperatures and frequencies of their test plan (5, 20, 30 C; ten frequencies from 0.01 to
25 Hz), through the shift factors log10 a_T = A1 (T - TREF) + A2 (T - TREF)^2, with multiplicative Gaussian noise
on |E*| and additive Gaussian noise on the phase angle from a seeded generator (the same arguments give the same
file).

MIX "sigmoid" instead makes a mix-like test that Burger's model cannot follow: |E*| of the sigmoidal master curve
log10(|E*|/MPa) = 1.5 + 3.0 / (1 + exp(-0.8 - 0.55 log10 f_r)) at TREF (about 30 to 30,000 MPa, illustrative
constants), with the phase angle of the approximate Kramers-Kronig relation, phase = 90 d log10|E*| / d log10 f_r
(Booij and Thoone 1982), the same shift factors and noise.

usage: make_synthetic.py MIX OUT.csv [--seed S]   (MIX: upper, mid, low, superpave, sma, sigmoid)
examples/modulus/chen_huang_shu_mid.csv is `make_synthetic.py mid chen_huang_shu_mid.csv`,
examples/modulus/sigmoid_mix.csv is `make_synthetic.py sigmoid sigmoid_mix.csv`."""
import cmath
import math
import sys

import numpy as np

MIXES = {  # E1 (MPa), eta1 (MPa s), E2 (MPa), eta2 (MPa s): Chen, Huang and Shu, Table 1
    "upper": (23.086, 1466.088, 26.129, 5.705),
    "mid": (21.025, 1170.580, 22.261, 4.622),
    "low": (18.650, 810.537, 15.789, 2.235),
    "superpave": (19.960, 1030.856, 19.255, 3.717),
    "sma": (15.996, 652.714, 10.891, 1.898),
}
TREF, A1, A2 = 20.0, -0.13, 0.0008  # C, 1/C, 1/C^2: illustrative shift factors, not a measured binder's
TEMPERATURES = (5.0, 20.0, 30.0)
FREQUENCIES = (0.01, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 25.0)
MODULUS_NOISE, PHASE_NOISE_DEG = 0.025, 1.0
SIGMOID = (1.5, 3.0, -0.8, -0.55)  # delta, alpha, beta, gamma: log10 MPa, reduced frequency in Hz


def burgers(mix, w):
    e1, eta1, e2, eta2 = MIXES[mix]
    return 1 / (1 / e1 + 1 / (1j * w * eta1) + 1 / (e2 + 1j * w * eta2))


def sigmoid(w):
    """|E*| (MPa) and phase angle (degrees) of the sigmoid at angular frequency w."""
    delta, alpha, beta, gamma = SIGMOID
    x = math.log10(w / (2 * math.pi))
    z = math.exp(beta + gamma * x)
    return 10 ** (delta + alpha / (1 + z)), 90 * (-alpha * gamma * z / (1 + z) ** 2)


def main():
    mix, out = sys.argv[1], sys.argv[2]
    seed = int(sys.argv[sys.argv.index("--seed") + 1]) if "--seed" in sys.argv else 1
    rng = np.random.default_rng(seed)
    if mix == "sigmoid":
        about = [f"# The sigmoidal master curve log10(|E*|/MPa) = {SIGMOID[0]} + {SIGMOID[1]} / (1 + exp({SIGMOID[2]}"
                 f" {SIGMOID[3]} log10 f_r)) at {TREF:g} C",
                 "# (illustrative constants of a mix), with the phase angle 90 d log10|E*| / d log10 f_r, shifted"
                 " by"]
    else:
        e1, eta1, e2, eta2 = MIXES[mix]
        about = [f"# Burger's model with Chen, Huang and Shu's '{mix}' constants (Table 1: E1 = {e1} MPa, eta1 = "
                 f"{eta1} MPa s,",
                 f"# E2 = {e2} MPa, eta2 = {eta2} MPa s) taken to hold at {TREF:g} C, shifted to each temperature by"]
    lines = [
        f"# Synthetic dynamic-modulus data, not lab data: made by examples/modulus/make_synthetic.py {mix} (seed {seed}).",
        *about,
        f"# log10 a_T = {A1} (T - {TREF:g}) + {A2} (T - {TREF:g})^2 (illustrative shift factors), with",
        f"# {100 * MODULUS_NOISE:g} % multiplicative noise on |E*| and {PHASE_NOISE_DEG:g} degree on the phase angle.",
        "temperature_c,frequency_hz,modulus_mpa,phase_angle_deg",
    ]
    for t in TEMPERATURES:
        log_a = A1 * (t - TREF) + A2 * (t - TREF) ** 2
        for f in FREQUENCIES:
            w = 2 * math.pi * f * 10**log_a
            if mix == "sigmoid":
                modulus, phase = sigmoid(w)
            else:
                e = burgers(mix, w)
                modulus, phase = abs(e), math.degrees(cmath.phase(e))
            modulus *= math.exp(MODULUS_NOISE * rng.standard_normal())
            phase = min(max(phase + PHASE_NOISE_DEG * rng.standard_normal(), 0.0), 90.0)
            lines.append(f"{t:g},{f:g},{modulus:.5g},{phase:.3f}")
    with open(out, "w") as fh:
        fh.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
