import pytest
import torch

from devrl.learning import nets
from devrl.learning.nets import BatchedAdam, BatchedMLP, FlatParameters, copy_where

SIZES = (3, 5, 2)


def _net(runs, seed=7):
    generators = [torch.Generator().manual_seed(seed + r) for r in range(runs)]
    return BatchedMLP(runs, SIZES, generators)


def _grad_step(flat, net, adam, x, active):
    flat.zero_grad()
    (net(x) ** 2).sum().backward()
    adam.step(active)


def test_flat_parameters_are_views_and_collect_the_gradients():
    net = _net(2)
    before = [p.detach().clone() for p in net.parameters()]
    flat = FlatParameters(net)
    assert flat.data.shape == (2, 3 * 5 + 5 + 5 * 2 + 2)
    for p, p0 in zip(net.parameters(), before):
        assert torch.equal(p, p0) and p.untyped_storage().data_ptr() == flat.data.untyped_storage().data_ptr()
    flat.data[1].zero_()
    assert all(p[1].abs().sum() == 0 for p in net.parameters())
    x = torch.randn(2, 4, 3, generator=torch.Generator().manual_seed(0))
    for _ in range(2):  # the second pass must not add to the first
        flat.zero_grad()
        (net(x) ** 2).sum().backward()
    expected = [p.grad.detach().clone() for p in net.parameters()]
    net.zero_grad()
    (net(x) ** 2).sum().backward()
    assert all(torch.equal(p.grad, e) for p, e in zip(net.parameters(), expected))
    assert torch.equal(flat.grad, torch.cat([e.reshape(2, -1) for e in expected], 1))


def test_copy_where_copies_only_the_chosen_runs():
    source, target = _net(3), _net(3, seed=20)
    keep = target.weights[0].detach().clone()
    copy_where(FlatParameters(target), FlatParameters(source), torch.tensor([True, False, True]))
    assert torch.equal(target.weights[0][[0, 2]], source.weights[0][[0, 2]])
    assert torch.equal(target.weights[0][1], keep[1])


def test_batched_adam_is_torch_adam_per_run():
    net = _net(2)
    reference = _net(1)
    reference.load_state_dict({k: v[:1] for k, v in net.state_dict().items()})
    flat = FlatParameters(net)
    adam = BatchedAdam(flat, lr=1e-2)
    torch_adam = torch.optim.Adam(reference.parameters(), lr=1e-2, eps=1e-7)
    x = torch.randn(2, 4, 3, generator=torch.Generator().manual_seed(0))
    for _ in range(5):
        _grad_step(flat, net, adam, x, torch.tensor([True, True]))
        reference.zero_grad()
        (reference(x[:1]) ** 2).sum().backward()
        torch_adam.step()
    for batched, single in zip(net.parameters(), reference.parameters()):
        torch.testing.assert_close(batched[:1], single, rtol=1e-6, atol=1e-7)


@pytest.mark.parametrize("idle_steps", [1, 2])
def test_idle_runs_keep_parameters_and_step_count(idle_steps):
    """Run 1 idles, then its first update must equal a fresh run's first update
    (bias correction at t = 1), and run 0 must not notice."""
    x = torch.randn(2, 4, 3, generator=torch.Generator().manual_seed(1))
    net, alone = _net(2), _net(2)
    flat, flat_alone = FlatParameters(net), FlatParameters(alone)
    adam, adam_alone = BatchedAdam(flat, 1e-2), BatchedAdam(flat_alone, 1e-2)
    before = flat.data.clone()
    for _ in range(idle_steps):
        _grad_step(flat, net, adam, x, torch.tensor([True, False]))
    assert torch.equal(flat.data[1], before[1]) and not torch.equal(flat.data[0], before[0])
    _grad_step(flat, net, adam, x, torch.tensor([True, True]))
    _grad_step(flat_alone, alone, adam_alone, x, torch.tensor([False, True]))
    torch.testing.assert_close(flat.data[1], flat_alone.data[1], rtol=0, atol=0)


def test_a_ring_sampled_as_the_code_never_draws_its_oldest_nor_its_newest_entry():
    """Capacity 5 after 7 entries 0..6: it holds 2..6 (oldest 2, newest 6), stored as
    [5, 6, 2, 3, 4]; the code's sampling draws among 3, 4, 5 only, the uniform among all."""
    from devrl.learning.replay import GroupedRing
    ring = GroupedRing(2, 5, {"x": ((), torch.long)})
    for value in range(7):
        ring.add_all({"x": torch.tensor([value, value])})
    u = torch.tensor([[0.0, 0.34, 0.5, 0.67, 0.999]] * 2)
    drawn = ring.sample(torch.arange(2), u, torch.tensor([True, False]))["x"]
    assert drawn[0].tolist() == [3, 4, 4, 5, 5]
    assert drawn[1].tolist() == [5, 6, 2, 3, 4]  # uniform over the stored order


def test_hand_written_backward_is_autograds_gradient_bit_for_bit():
    """Loss on the first 3 of 6 rows: ``backward`` from the output's gradient on
    those rows writes the gradients autograd accumulates, bit for bit."""
    net = BatchedMLP(2, (3, 5, 4, 2), [torch.Generator().manual_seed(r) for r in range(2)])
    flat = FlatParameters(net)
    g = torch.Generator().manual_seed(3)
    x, weights = torch.randn(2, 6, 3, generator=g), torch.randn(2, 6, 2, generator=g)
    weights[:, 3:] = 0  # rows 3-5 carry no loss, as a minibatch's next states
    flat.zero_grad()
    (net(x) * weights).sum().backward()
    expected = flat.grad.clone()
    assert expected.abs().sum() > 0
    flat.grad.fill_(float("nan"))  # backward must overwrite every gradient
    net.backward(net.activations(x), weights)
    assert torch.equal(flat.grad, expected)
    flat.grad.fill_(float("nan"))
    net.backward(net.activations(x), weights[:, :3])
    torch.testing.assert_close(flat.grad, expected, rtol=1e-6, atol=1e-7)


def test_backward_skips_the_zero_rows_only_where_the_probe_finds_them_exact(monkeypatch):
    net = _net(2)
    asked = []

    def probe(*args):
        asked.append(args)
        return exact
    monkeypatch.setattr(nets, "zero_rows_drop_exactly", probe)
    exact = True
    assert net.backward_rows(6, 3) == 3
    exact = False
    assert net.backward_rows(6, 3) == 6
    assert net.backward_rows(3, 3) == 3 and len(asked) == 2  # nothing to skip: no probe
    assert asked[0] == (2, SIZES, 6, 3, torch.float32, "cpu", torch.get_num_threads(),
                        torch.get_float32_matmul_precision())


def test_the_probe_compares_the_numbers_of_both_backwards(monkeypatch):
    """A product whose rounding moves with the length of its sum (as a kernel
    blocking 6 rows unlike 3 could) is found out; one exact in any order is not."""
    real = torch.bmm
    cases = {"exact": (lambda a, b: (a.double() @ b.double()).float(), True),
             "by length": (lambda a, b: real(a, b) + 1e-3 * a.shape[-1], False)}
    for name, (product, expected) in cases.items():
        nets.zero_rows_drop_exactly.cache_clear()
        monkeypatch.setattr(torch, "bmm", product)
        assert nets.zero_rows_drop_exactly(2, (3, 4, 2), 6, 3, torch.float32, "cpu", 1,
                                           "highest") is expected, name
    nets.zero_rows_drop_exactly.cache_clear()


def test_adams_fast_path_gives_torch_adams_numbers_and_survives_a_reload():
    """The fused kernel called on the active rows (step counts in one tensor)
    against torch's Adam.step on every row, through idle runs and a state reload."""
    x = torch.randn(3, 4, 3, generator=torch.Generator().manual_seed(2))
    nets = [_net(3), _net(3)]
    flats = [FlatParameters(n) for n in nets]
    adams = [BatchedAdam(f, 1e-2) for f in flats]
    adams[1].fused = False  # the reference: torch's own Adam.step every time
    pattern = [[True, False, True], [True, True, True], [False, True, True], [True, True, False]]
    for i, on in enumerate(pattern * 2):
        if i == 4:  # a checkpoint's round trip
            adams[0].load_state_dict(adams[0].state_dict())
        for flat, net, adam in zip(flats, nets, adams):
            _grad_step(flat, net, adam, x, torch.tensor(on))
    assert torch.equal(flats[0].data, flats[1].data)
    assert adams[0].counts.tolist() == [6, 6, 6]
    steps = [adams[1].adam.state[row]["step"].item() for row in adams[1].rows]
    assert steps == [6, 6, 6]
