#!/usr/bin/env python3
"""PyTorch's side of the peer comparison: the Fisher-vector product F v = (1/n) Jᵀ(J v), one
forward plus one backward pass, and the exact step (explicit J, F, Cholesky) on the paper's
three Q-networks (tanh, linear output), CPU, one thread, float64 and float32.

For F v every way a PyTorch user would write it is timed and the fastest is reported, so the
comparison is against PyTorch at its best:
  double-backward   the R-op trick of BackPACK/curvlinops: J v as the derivative of Jᵀu in u,
                    then Jᵀ(J v) — on a cached forward graph, and rebuilt every product;
  functorch         functorch.jvp for J v and a cached functorch.vjp for Jᵀ;
  forward-mode      torch.autograd.forward_ad dual numbers for J v, a cached graph for Jᵀ.
All methods are checked against each other (and against explicit J) before they are timed.

Prints one JSON object per line: {"case", "network", "n", "dtype", "method", "seconds"} where
seconds is the median over --repetitions of the mean time of one call in a timed loop.
"""
import argparse
import json
import statistics
import sys
import time

import torch

try:
    import functorch
except ImportError:  # functorch ships with Debian's python3-torch 1.13; without it, skip it
    functorch = None

NETWORKS = {"4-64-2": [4, 64, 2], "6-64-64-3": [6, 64, 64, 3], "8-256-128-4": [8, 256, 128, 4]}


def make_net(widths, dtype, seed):
    torch.manual_seed(seed)
    layers = []
    for i in range(len(widths) - 1):
        layers.append(torch.nn.Linear(widths[i], widths[i + 1], dtype=dtype))
        if i + 2 < len(widths):
            layers.append(torch.nn.Tanh())
    return torch.nn.Sequential(*layers)


def median_seconds(fn, repetitions, min_time):
    fn()  # warm-up (allocator, lazy initialisation)
    loops = 1
    while True:  # grow the loop until one measurement takes min_time
        t = time.perf_counter()
        for _ in range(loops):
            fn()
        if time.perf_counter() - t >= min_time or loops >= 1 << 20:
            break
        loops *= 2
    samples = []
    for _ in range(repetitions):
        t = time.perf_counter()
        for _ in range(loops):
            fn()
        samples.append((time.perf_counter() - t) / loops)
    return statistics.median(samples)


def fisher_vector_methods(net, states):
    """Callables v -> F v, by method name, each with its set-up done once."""
    params = list(net.parameters())
    n = states.shape[0]
    methods = {}

    def unflat(v):
        out, i = [], 0
        for p in params:
            out.append(v[i:i + p.numel()].view_as(p))
            i += p.numel()
        return out

    def flat(grads):
        return torch.cat([g.reshape(-1) for g in grads])

    # double-backward on a cached graph: out and Jᵀu (as a function of a dummy u) built once
    out = net(states)
    u = torch.zeros_like(out, requires_grad=True)
    jt_u = torch.autograd.grad(out, params, u, create_graph=True)

    def double_backward_cached(v):
        jv = torch.autograd.grad(jt_u, u, unflat(v), retain_graph=True)[0]
        return flat(torch.autograd.grad(out, params, jv / n, retain_graph=True))

    methods["double-backward (cached graph)"] = double_backward_cached

    def double_backward_fresh(v):
        o = net(states)
        w = torch.zeros_like(o, requires_grad=True)
        g = torch.autograd.grad(o, params, w, create_graph=True)
        jv = torch.autograd.grad(g, w, unflat(v), retain_graph=True)[0]
        return flat(torch.autograd.grad(o, params, jv / n))

    methods["double-backward"] = double_backward_fresh

    if functorch is not None:
        fmodel, fparams = functorch.make_functional(net)
        fparams = tuple(p.detach() for p in fparams)

        def f(*ps):
            return fmodel(ps, states)

        _, vjp_fn = functorch.vjp(f, *fparams)  # cached forward for Jᵀ

        def functorch_jvp_vjp(v):
            _, jv = functorch.jvp(f, fparams, tuple(unflat(v)))
            return flat(vjp_fn(jv / n))

        methods["functorch jvp + vjp"] = functorch_jvp_vjp

    import torch.autograd.forward_ad as fwad

    def forward_mode(v):
        tangents = unflat(v)
        with fwad.dual_level():
            x = states
            k = 0
            for layer in net:
                if isinstance(layer, torch.nn.Linear):
                    w = fwad.make_dual(layer.weight.detach(), tangents[k])
                    b = fwad.make_dual(layer.bias.detach(), tangents[k + 1])
                    k += 2
                    x = torch.nn.functional.linear(x, w, b)
                else:
                    x = layer(x)
            jv = fwad.unpack_dual(x).tangent
        return flat(torch.autograd.grad(out, params, jv / n, retain_graph=True))

    methods["forward-mode + cached vjp"] = forward_mode
    return methods


def explicit_jacobian(net, states):
    params = list(net.parameters())
    out = net(states)
    rows = []
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            g = torch.autograd.grad(out[i, j], params, retain_graph=True)
            rows.append(torch.cat([x.reshape(-1) for x in g]))
    return torch.stack(rows)


def exact_step_methods(net, states, g, damping):
    """(F + d I)⁻¹ g from scratch: forward pass, explicit J, F = JᵀJ / n, Cholesky, solve."""
    n = states.shape[0]
    p = g.numel()
    methods = {}
    if functorch is not None:
        fmodel, fparams = functorch.make_functional(net)
        fparams = tuple(q.detach() for q in fparams)

        def f(*ps):
            return fmodel(ps, states).reshape(-1)

        def jacrev_step():
            jac = functorch.jacrev(f, argnums=tuple(range(len(fparams))))(*fparams)
            j = torch.cat([x.reshape(x.shape[0], -1) for x in jac], dim=1)
            a = j.T @ j / n
            a.diagonal().add_(damping)
            c = torch.linalg.cholesky(a)
            return torch.cholesky_solve(g.view(p, 1), c).view(p)

        methods["functorch jacrev + cholesky"] = jacrev_step

    def autograd_jacobian_step():
        params = tuple(q.detach() for q in net.parameters())

        def f(*ps):
            return functional_forward(net, ps, states)

        jac = torch.autograd.functional.jacobian(f, params, vectorize=True)
        j = torch.cat([x.reshape(x.shape[0], -1) for x in jac], dim=1)
        a = j.T @ j / n
        a.diagonal().add_(damping)
        c = torch.linalg.cholesky(a)
        return torch.cholesky_solve(g.view(p, 1), c).view(p)

    methods["autograd.functional.jacobian + cholesky"] = autograd_jacobian_step
    return methods


def functional_forward(net, ps, states):
    x = states
    k = 0
    for layer in net:
        if isinstance(layer, torch.nn.Linear):
            x = torch.nn.functional.linear(x, ps[k], ps[k + 1])
            k += 2
        else:
            x = layer(x)
    return x.reshape(-1)


def emit(record):
    print(json.dumps(record), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--networks", default=",".join(NETWORKS), help="comma-separated names")
    ap.add_argument("--batches", default="32,128")
    ap.add_argument("--dtypes", default="float64,float32")
    ap.add_argument("--cases", default="fisher_vector,forward_backward,exact_step")
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--min-time", type=float, default=0.2, help="seconds per measurement")
    ap.add_argument("--damping", type=float, default=6.0)
    args = ap.parse_args()
    torch.set_num_threads(1)
    cases = args.cases.split(",")
    for name in args.networks.split(","):
        if name not in NETWORKS:
            sys.exit(f"torch_fisher.py: unknown network '{name}' (known: {', '.join(NETWORKS)})")
        for n in (int(x) for x in args.batches.split(",")):
            for dtype_name in args.dtypes.split(","):
                dtype = {"float64": torch.float64, "float32": torch.float32}[dtype_name]
                net = make_net(NETWORKS[name], dtype, 42)
                gen = torch.Generator().manual_seed(7)
                states = torch.randn(n, NETWORKS[name][0], generator=gen, dtype=dtype)
                p = sum(q.numel() for q in net.parameters())
                v = torch.randn(p, generator=gen, dtype=dtype)
                base = {"network": name, "n": n, "dtype": dtype_name}
                if "fisher_vector" in cases:
                    methods = fisher_vector_methods(net, states)
                    ref = None
                    if p <= 5000:
                        j = explicit_jacobian(net, states).detach()
                        ref = j.T @ (j @ v) / n
                    tol = 1e-10 if dtype == torch.float64 else 1e-4
                    for method, fn in methods.items():
                        y = fn(v).detach()
                        check = ref
                        if check is None:  # too large for explicit J: against the first method
                            check = methods["double-backward (cached graph)"](v).detach()
                        err = float((y - check).norm() / check.norm())
                        if err > tol:
                            sys.exit(f"torch_fisher.py: {method} disagrees on {name} n={n}: {err:.2e}")
                        emit({**base, "case": "fisher_vector", "method": method,
                              "seconds": median_seconds(lambda: fn(v), args.repetitions, args.min_time)})
                if "forward_backward" in cases:
                    u = torch.randn(n, NETWORKS[name][-1], generator=gen, dtype=dtype)

                    def fb():
                        net.zero_grad(set_to_none=True)
                        net(states).backward(u)

                    emit({**base, "case": "forward_backward", "method": "forward + backward",
                          "seconds": median_seconds(fb, args.repetitions, args.min_time)})
                if "exact_step" in cases and p <= 5000:
                    g = torch.randn(p, generator=gen, dtype=dtype)
                    for method, fn in exact_step_methods(net, states, g, args.damping).items():
                        emit({**base, "case": "exact_step", "method": method,
                              "seconds": median_seconds(fn, args.repetitions, args.min_time)})


if __name__ == "__main__":
    main()
