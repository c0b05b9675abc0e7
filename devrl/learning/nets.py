"""Neural networks with a leading run axis: R independent networks in one tensor.

Layer weights have shape (R, fan_in, fan_out) and inputs (R, N, fan_in), so a
forward pass of all runs is one batched matrix product per layer. Adam is
elementwise, so Adam over each run's slice of these tensors, minimising the
*sum* over runs of each run's loss, is exactly R independent Adams.
"""

from __future__ import annotations

import functools
import math
import warnings

import torch
from torch import nn


def lecun_uniform_(weight: torch.Tensor, generators) -> None:
    """LeCun-uniform U(±sqrt(3 / fan_in)) per run, from each run's generator."""
    bound = math.sqrt(3.0 / weight.shape[1])
    uniform_(weight, -bound, bound, generators)


def uniform_(weight: torch.Tensor, low: float, high: float, generators) -> None:
    """Fill ``weight[r]`` from U(low, high) drawn with ``generators[r]``."""
    with torch.no_grad():
        for r, generator in enumerate(generators):
            sample = torch.rand(weight.shape[1:], generator=generator, dtype=weight.dtype)
            weight[r].copy_(low + (high - low) * sample)


class BatchedMLP(nn.Module):
    """R multilayer perceptrons with ReLU hidden layers and a linear output.

    ``sizes`` = (input, hidden..., output). Hidden weights are LeCun-uniform,
    output weights U(±``out_scale``), biases zero (the original Keras code of
    Chapter 4; Chapter 3 passes its own ``init``).
    """

    def __init__(self, runs: int, sizes, generators, out_scale: float = 3e-4):
        super().__init__()
        if len(generators) != runs:
            raise ValueError(f"{len(generators)} generators for {runs} runs")
        self.weights = nn.ParameterList()
        self.biases = nn.ParameterList()
        for fan_in, fan_out in zip(sizes[:-1], sizes[1:]):
            self.weights.append(nn.Parameter(torch.empty(runs, fan_in, fan_out)))
            self.biases.append(nn.Parameter(torch.zeros(runs, 1, fan_out)))
        for weight in self.weights[:-1]:
            lecun_uniform_(weight, generators)
        uniform_(self.weights[-1], -out_scale, out_scale, generators)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(R, N, input) -> (R, N, output)."""
        return self.activations(x)[-1]

    def activations(self, x: torch.Tensor) -> list[torch.Tensor]:
        """The input, each hidden layer's ReLU output and the output, each (R, N, ·)."""
        layers = [x]
        last = len(self.weights) - 1
        for i, (weight, bias) in enumerate(zip(self.weights, self.biases)):
            x = torch.baddbmm(bias, x, weight)
            if i < last:
                x = torch.relu(x)
            layers.append(x)
        return layers

    @torch.no_grad()
    def backward(self, layers: list[torch.Tensor], grad: torch.Tensor) -> None:
        """Write into every parameter's ``.grad`` the gradient of Σ grad · output.

        It is computed from :meth:`activations`' ``layers`` and ``grad`` (R, M,
        output), the output's gradient on the first M of its N rows (the others
        carry no loss).

        With M = N these are the products and reductions of autograd's backward
        of :meth:`forward`, in its order and shapes, so its numbers bit for bit,
        without building a graph. With M < N the same gradient up to rounding
        (the products' sums run over M rows instead of N).
        """
        rows = grad.shape[1]
        for i in range(len(self.weights) - 1, -1, -1):
            weight, below = self.weights[i], layers[i][:, :rows]
            weight.grad.copy_(torch.bmm(below.transpose(1, 2), grad))
            self.biases[i].grad.copy_(grad.sum(1, keepdim=True))
            if i > 0:
                grad = torch.ops.aten.threshold_backward(
                    torch.bmm(grad, weight.transpose(1, 2)), below, 0)

    def backward_rows(self, total: int, rows: int) -> int:
        """How many of a layer's ``total`` rows :meth:`backward` must run over: ``rows`` or ``total``.

        When only the first ``rows`` carry loss, for :meth:`backward` to write the
        numbers of a backward over all ``total`` it must run over ``rows`` where
        this machine's kernels give them (their sums skip the zero rows without
        changing their order: :func:`zero_rows_drop_exactly`), else ``total``.
        Where the other rows' activations are finite: an infinite one times its
        zero gradient is NaN over all rows, nothing over the first."""
        if rows == total:
            return total
        weight = self.weights[0]
        sizes = (weight.shape[1], *(w.shape[2] for w in self.weights))
        exact = zero_rows_drop_exactly(weight.shape[0], sizes, total, rows, weight.dtype,
                                       str(weight.device), torch.get_num_threads(),
                                       torch.get_float32_matmul_precision())
        return rows if exact else total


def _grad(p: torch.Tensor) -> torch.Tensor:
    """``p``'s gradient, which a backward pass has written."""
    assert p.grad is not None, "no backward pass wrote this gradient"
    return p.grad


@functools.cache
@torch.no_grad()
def zero_rows_drop_exactly(runs: int, sizes: tuple[int, ...], total: int, rows: int,
                           dtype: torch.dtype, device: str, threads: int,
                           precision: str) -> bool:
    """Whether dropping zero rows leaves :meth:`BatchedMLP.backward`'s gradients unchanged here.

    That is, whether :meth:`BatchedMLP.backward` over the first ``rows`` of
    ``total`` rows writes, here, the gradients of one over all ``total`` whose
    other rows are zero: checked once per process and shapes on random numbers,
    with the parameters laid out as in training (views of one flat buffer,
    :class:`FlatParameters`), since a kernel's order of summation depends on the
    shapes, strides, device, threads and ``precision`` (torch's float32 matmul
    precision), not on the values. Equal as numbers: a zero gradient's sign may
    differ, which no Adam state or parameter keeps (its moments stay +0)."""
    generators = [torch.Generator().manual_seed(r) for r in range(runs)]
    net = BatchedMLP(runs, sizes, generators).to(device=device, dtype=dtype)
    FlatParameters(net)  # the parameters and gradients become its views
    g = torch.Generator().manual_seed(0)
    x = torch.randn(runs, total, sizes[0], generator=g, dtype=dtype).to(device)
    grad = torch.randn(runs, total, sizes[-1], generator=g, dtype=dtype).to(device)
    grad[:, rows:] = 0
    layers = net.activations(x)
    net.backward(layers, grad)
    over_all = [_grad(p).clone() for p in net.parameters()]
    net.backward(layers, grad[:, :rows])
    return all(torch.equal(_grad(p), q) for p, q in zip(net.parameters(), over_all))


class FlatParameters:
    """A network's stacked parameters and their gradients, as views of two (R, P) buffers.

    The parameters are views of one (R, P) buffer and their gradients views of
    another: run r's P parameters are row r.

    Whole-network passes (Adam, soft target updates, copies) then take one
    operation per run or per network instead of one per layer. Build it after
    moving the network to its device (``Module.to`` replaces the storage).
    """

    def __init__(self, module: nn.Module):
        self.params = list(module.parameters())
        runs = self.params[0].shape[0]
        sizes = [p[0].numel() for p in self.params]
        like = self.params[0]
        self.data = torch.empty(runs, sum(sizes), dtype=like.dtype, device=like.device)
        self.grad = torch.zeros_like(self.data)
        self._views = []
        offset = 0
        for p, size in zip(self.params, sizes):
            block = slice(offset, offset + size)
            self.data[:, block].copy_(p.detach().reshape(runs, size))
            p.data = self.data[:, block].view(p.shape)
            self._views.append(self.grad[:, block].view(p.shape))
            offset += size
        self.link_gradients()
        # A parameter's gradient must share its row-strided layout for Adam to see
        # each run's row; autograd's accumulation into it is correct, only its
        # layout check (meant for data-parallel bucketing) complains. Set here, not
        # at import: ``warnings.catch_warnings`` (pytest's, for one) drops filters
        # added inside it.
        warnings.filterwarnings("ignore", "grad and param do not obey the gradient layout contract")

    def link_gradients(self) -> None:
        """Point every parameter's ``.grad`` at its view of :attr:`grad`."""
        for p, view in zip(self.params, self._views):
            if p.grad is not view:
                p.grad = view

    def zero_grad(self) -> None:
        """Zero all gradients in one pass, keeping autograd accumulating into :attr:`grad`."""
        self.link_gradients()
        self.grad.zero_()

    def state_dict(self) -> dict:
        return {"data": self.data.detach()}

    def load_state_dict(self, state: dict) -> None:
        with torch.no_grad():
            self.data.copy_(state["data"])


class BatchedAdam:
    """Adam (Kingma & Ba 2015) over a network's :class:`FlatParameters`, with a step count per run.

    torch's fused Adam sees each run's row as a parameter of its own, so every
    run has its own moments and step count. ``step(active)`` hides the rows of
    the idle runs: Adam skips them, step count included, so a run's updates
    (bias correction included) are the same whether it trains alone or beside
    runs that started earlier. The default ε = 1e-7 is Keras', the framework of
    the original code.
    """

    def __init__(self, flat: FlatParameters, lr: float, betas=(0.9, 0.999), eps: float = 1e-7):
        self.rows, self.grads = list(flat.data.detach()), list(flat.grad)
        self.fused = flat.data.device.type in ("cpu", "cuda")
        self.adam = torch.optim.Adam(self.rows, lr=lr, betas=betas, eps=eps, fused=self.fused)
        self._lists: dict[tuple, tuple] = {}
        self.counts: torch.Tensor | None = None  # every row's step count, once linked

    @torch.no_grad()
    def step(self, active: torch.Tensor) -> None:
        on = tuple(active.tolist())
        if self.fused and all(self.adam.state.get(row) for row, o in zip(self.rows, on) if o):
            self._fused_step(on)
            return
        for row, grad, o in zip(self.rows, self.grads, on):
            row.grad = grad if o else None
        self.adam.step()
        self._lists.clear()

    def _fused_step(self, on: tuple) -> None:
        """Step the active rows with torch's fused Adam kernel, called as ``Adam.step`` calls it.

        It runs without ``Adam.step``'s Python over every row and with the rows'
        step counts as views of one tensor, incremented at once (with a few
        hundred rows, those are most of Adam's time): the same kernel, the same
        numbers."""
        if on not in self._lists:
            linked = self._link_step_counts()
            states = [self.adam.state[row] for row, o in zip(self.rows, on) if o]
            self._lists[on] = ([row for row, o in zip(self.rows, on) if o],
                               [grad for grad, o in zip(self.grads, on) if o],
                               [s["exp_avg"] for s in states], [s["exp_avg_sq"] for s in states],
                               [s["step"] for s in states],
                               torch.tensor(on, dtype=linked.dtype, device=linked.device))
        rows, grads, exp_avgs, exp_avg_sqs, steps, increment = self._lists[on]
        counts = self.counts
        assert counts is not None, "linked when the first lists were built"
        counts += increment
        group = self.adam.param_groups[0]
        torch._fused_adam_(rows, grads, exp_avgs, exp_avg_sqs, [], steps, amsgrad=False,
                           lr=group["lr"], beta1=group["betas"][0], beta2=group["betas"][1],
                           weight_decay=0.0, eps=group["eps"], maximize=False,
                           grad_scale=None, found_inf=None)

    def _link_step_counts(self) -> torch.Tensor:
        """Make every started row's step count a view of :attr:`counts` (R,), and return it."""
        like = next(s["step"] for s in self.adam.state.values() if s)
        if self.counts is None:
            self.counts = torch.zeros(len(self.rows), dtype=like.dtype, device=like.device)
        counts = self.counts
        for r, row in enumerate(self.rows):
            state = self.adam.state.get(row)
            if state and state["step"].data_ptr() != counts[r].data_ptr():
                counts[r] = state["step"]
                state["step"] = counts[r]
        return counts

    def state_dict(self) -> dict:
        return self.adam.state_dict()

    def load_state_dict(self, state: dict) -> None:
        self.adam.load_state_dict(state)
        self._lists.clear()  # the loaded states are new tensors


def flush_subnormals() -> None:
    """Flush subnormal floats to zero in this process's CPU arithmetic.

    Adam's moments of parameters whose gradient is zero (dead ReLU units) decay
    geometrically through the subnormal range, where x86 arithmetic is 10-20×
    slower; rounding them to zero changes no result beyond 1e-38.
    """
    torch.set_flush_denormal(True)


def copy_where(target: FlatParameters, source: FlatParameters, runs: torch.Tensor) -> None:
    """Copy ``source``'s parameters into ``target`` for the runs where ``runs`` is true."""
    with torch.no_grad():
        target.data.copy_(torch.where(runs[:, None], source.data, target.data))
