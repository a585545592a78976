#!/usr/bin/env python3
"""A peer of nauplius for benchmarks/peers/compare.sh: scipy.integrate.solve_bvp on the
Pontryagin boundary-value problem of the normal extremals, written as a scipy user would,
independent of nauplius: its own model (docs/model.md §2, checked against the independent
values of tests/data/reference/brackets.json by `bvp_peer.py check`), its own reading of the BC
text with the transversality conditions (docs/model.md §6), complex-step derivatives for the
costate equation.

  bvp_peer.py perturb SHOOT.json OUT.json [--scale 1e-3] [--seed 1]
      the shoot result's nodes with every entry moved by scale·N(0, 1): the warm guess given to
      both programs (nauplius reads it with --guess)
  bvp_peer.py solve GUESS.json [--tol 1e-8]
      solve_bvp from the guess's nodes (the initial mesh); prints one JSON object: status,
      energy (2·H·T and the quadrature of |u|²), seconds (solve_bvp alone), the collocation
      residual, and the solution re-integrated with DOP853 at rtol 1e-12 between the guess's
      node times: the largest jump at a node or BC residual
  bvp_peer.py check
      the control fields F1, F2 against tests/data/reference/brackets.json (25 digits)
"""
import argparse
import json
import math
import os
import re
import sys
import time

import numpy as np
from scipy.integrate import solve_bvp, solve_ivp

COMPONENTS = ["x", "y", "phi", "theta1", "theta2"]


def body_velocities(phi, theta1, theta2):
    """w_i = M(α)⁻¹ K_i(α) for both legs (docs/model.md §2); arrays broadcast, complex allowed."""
    a1, a2 = theta1 + phi, theta2 + phi
    s1, c1, s2, c2 = np.sin(a1), np.cos(a1), np.sin(a2), np.cos(a2)
    m = np.empty(np.broadcast(a1, a2).shape + (3, 3), dtype=np.result_type(a1, a2, float))
    m[..., 0, 0] = 2 + s1 * s1 + s2 * s2
    m[..., 1, 1] = 2 + c1 * c1 + c2 * c2
    m[..., 0, 1] = m[..., 1, 0] = -(s1 * c1 + s2 * c2)
    m[..., 0, 2] = m[..., 2, 0] = -(s1 + s2)
    m[..., 1, 2] = m[..., 2, 1] = c1 + c2
    m[..., 2, 2] = 2.0
    k = np.stack([np.stack([s1, -c1, np.full_like(s1, -2 / 3)], -1),
                  np.stack([s2, -c2, np.full_like(s2, -2 / 3)], -1)], -1)  # (..., 3, 2)
    return np.linalg.solve(m, k)  # (..., 3, 2): column i is w_i


def fields(q):
    """F_1, F_2 at states q (5, n) as an array (n, 5, 2)."""
    w = body_velocities(q[2], q[3], q[4])
    f = np.zeros(w.shape[:-2] + (5, 2), dtype=w.dtype)
    f[..., :3, :] = w
    f[..., 3, 0] = 1.0
    f[..., 4, 1] = 1.0
    return f


def switching(q, p):
    """P_i = p·F_i(q), shape (n, 2)."""
    return np.einsum("kn,nki->ni", p, fields(q))


def rhs(t, z):
    """The normal flow: q' = Σ P_i F_i, p' = −∂H/∂q with H = ½ΣP_i² (complex step in φ, θ)."""
    q, p = z[:5], z[5:]
    f = fields(q)
    big_p = np.einsum("kn,nki->ni", p, f)
    dq = np.einsum("nki,ni->kn", f, big_p)
    dp = np.zeros_like(p)
    step = 1e-30
    for j in (2, 3, 4):  # x, y do not enter F
        qc = q.astype(complex)
        qc[j] += 1j * step
        hc = 0.5 * np.sum(switching(qc, p.astype(complex)) ** 2, axis=1)
        dp[j] = -hc.imag / step
    return np.vstack([dq, dp])


def parse_value(text):
    text = text.strip()
    if not re.fullmatch(r"[0-9eE+\-*/(). pi]+", text):
        raise ValueError(f"unsupported value '{text}'")
    return float(eval(text, {"__builtins__": {}}, {"pi": math.pi}))  # digits, pi, + - * / ( )


def parse_bc(text):
    """Equations a·c(0) + b·c(T) = v per component (the docs/cli.md grammar's forms)."""
    equations = []
    for item in re.split(r"[;,]", text):
        item = item.strip()
        if not item:
            continue
        if item == "stroke":
            equations += [(3, -1.0, 1.0, 0.0), (4, -1.0, 1.0, 0.0)]
            continue
        m = re.fullmatch(r"(\w+)\((0|T)\)\s*=\s*(.+)", item)
        if not m or m.group(1) not in COMPONENTS:
            raise ValueError(f"unsupported BC item '{item}'")
        c, side, rest = COMPONENTS.index(m.group(1)), m.group(2), m.group(3).strip()
        coupled = re.fullmatch(rf"{m.group(1)}\(0\)\s*(?:([+-])\s*(.+))?", rest)
        if side == "T" and coupled:
            sign = -1.0 if coupled.group(1) == "-" else 1.0
            value = sign * parse_value(coupled.group(2)) if coupled.group(2) else 0.0
            equations.append((c, -1.0, 1.0, value))
        else:
            equations.append((c, 1.0, 0.0, parse_value(rest)) if side == "0"
                             else (c, 0.0, 1.0, parse_value(rest)))
    for c in (0, 1):  # x(0) = y(0) = 0 unless given
        if not any(e[0] == c and e[1] != 0 and e[2] == 0 for e in equations):
            equations.append((c, 1.0, 0.0, 0.0))
    return equations


def boundary_residual(za, zb, equations):
    """The BC's equations and, per component, the transversality conditions: (−p_c(0), p_c(T))
    lies in the span of the normals (a, b) of c's equations (docs/model.md §6)."""
    res = []
    for c in range(5):
        own = [e for e in equations if e[0] == c]
        res += [a * za[c] + b * zb[c] - v for _, a, b, v in own]
        if len(own) == 0:
            res += [za[5 + c], zb[5 + c]]
        elif len(own) == 1:
            _, a, b = own[0][:3]
            res.append(b * za[5 + c] + a * zb[5 + c])
    return np.array(res)


def load_nodes(path):
    with open(path) as f:
        doc = json.load(f)
    nodes = np.array(doc["nodes"], dtype=float)
    return doc, nodes[:, 0], nodes[:, 1:].T


def perturb(args):
    doc, t, z = load_nodes(args.shoot)
    rng = np.random.default_rng(args.seed)
    z = z + args.scale * rng.standard_normal(z.shape)
    doc["nodes"] = np.column_stack([t, z.T]).tolist()
    with open(args.out, "w") as f:
        json.dump(doc, f)


def solve(args):
    doc, t, z = load_nodes(args.guess)
    equations = parse_bc(doc["bc"])
    started = time.perf_counter()
    sol = solve_bvp(rhs, lambda za, zb: boundary_residual(za, zb, equations), t, z,
                    tol=args.tol, max_nodes=100000)
    seconds = time.perf_counter() - started
    horizon = t[-1]
    h = 0.5 * np.sum(switching(sol.y[:5, :1], sol.y[5:, :1]) ** 2)
    grid = np.linspace(0.0, horizon, 20001)
    u2 = np.sum(switching(*np.split(sol.sol(grid), 2)) ** 2, axis=1)
    # Re-integrated piecewise between the guess's node times, as nauplius verifies its own
    # nodes (one integration over [0, T] would measure the flow's conditioning, |STM| ~ 1e6 on
    # the elastica, rather than the solution): the largest jump at a node and the BC residual.
    endpoint = 0.0
    for a, b in zip(t[:-1], t[1:]):
        ivp = solve_ivp(lambda s, y: rhs(s, y[:, None])[:, 0], (a, b), sol.sol(a),
                        method="DOP853", rtol=1e-12, atol=1e-14)
        endpoint = max(endpoint, float(np.max(np.abs(ivp.y[:, -1] - sol.sol(b)))))
    bc = boundary_residual(sol.sol(0.0), ivp.y[:, -1], equations)
    endpoint = max(endpoint, float(np.max(np.abs(bc))))
    print(json.dumps({
        "status": "converged" if sol.status == 0 else f"status {sol.status}: {sol.message}",
        "energy": 2 * h * horizon, "energy_quadrature": float(np.trapz(u2, grid)),
        "seconds": seconds, "mesh": int(sol.x.size),
        "max_rms_residual": float(np.max(sol.rms_residuals)),
        "endpoint_error": endpoint,
    }))
    return 0 if sol.status == 0 else 1


def check(_args):
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tests", "data",
                        "reference", "brackets.json")
    with open(path) as f:
        ref = json.load(f)
    worst = 0.0
    for state in ref["states"]:
        q = np.array([[float(v)] for v in state["state"]])
        f = fields(q)[0]
        for i in range(2):
            expected = np.array([float(v) for v in state["fields"][f"F{i + 1}"]])
            worst = max(worst, float(np.max(np.abs(f[:, i] - expected))))
    print(f"F1, F2 against brackets.json: largest difference {worst:.1e}")
    return 0 if worst < 1e-13 else 1


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("perturb")
    p.add_argument("shoot")
    p.add_argument("out")
    p.add_argument("--scale", type=float, default=1e-3)
    p.add_argument("--seed", type=int, default=1)
    s = sub.add_parser("solve")
    s.add_argument("guess")
    s.add_argument("--tol", type=float, default=1e-8)
    sub.add_parser("check")
    args = parser.parse_args()
    return {"perturb": perturb, "solve": solve, "check": check}[args.command](args) or 0


if __name__ == "__main__":
    sys.exit(main())
