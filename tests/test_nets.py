import torch

from devrl.nets import BatchedAdam, BatchedMLP

SIZES = (3, 5, 2)


def _net(runs):
    generators = [torch.Generator().manual_seed(7 + r) for r in range(runs)]
    return BatchedMLP(runs, SIZES, generators)


def _grad_step(net, adam, x, active):
    net.zero_grad()
    (net(x) ** 2).sum().backward()
    adam.step(active)


def test_batched_adam_is_torch_adam_per_run():
    net = _net(2)
    reference = _net(1)
    reference.load_state_dict({k: v[:1] for k, v in net.state_dict().items()})
    adam = BatchedAdam(net.parameters(), 2, lr=1e-2)
    torch_adam = torch.optim.Adam(reference.parameters(), lr=1e-2, eps=1e-7)
    x = torch.randn(2, 4, 3, generator=torch.Generator().manual_seed(0))
    for _ in range(5):
        _grad_step(net, adam, x, torch.tensor([True, True]))
        reference.zero_grad()
        (reference(x[:1]) ** 2).sum().backward()
        torch_adam.step()
    for batched, single in zip(net.parameters(), reference.parameters()):
        torch.testing.assert_close(batched[:1], single, rtol=1e-6, atol=1e-7)


def test_idle_runs_keep_parameters_and_step_count():
    """Run 1 idles for two steps, then its first update must equal a fresh run's first
    update (bias correction at t = 1), and run 0 must not notice."""
    x = torch.randn(2, 4, 3, generator=torch.Generator().manual_seed(1))
    net, alone = _net(2), _net(2)
    adam, adam_alone = BatchedAdam(net.parameters(), 2, 1e-2), BatchedAdam(alone.parameters(), 2, 1e-2)
    before = [p.detach().clone() for p in net.parameters()]
    for _ in range(2):
        _grad_step(net, adam, x, torch.tensor([True, False]))
    for p, p0 in zip(net.parameters(), before):
        assert torch.equal(p[1], p0[1]) and not torch.equal(p[0], p0[0])
    _grad_step(net, adam, x, torch.tensor([True, True]))
    _grad_step(alone, adam_alone, x, torch.tensor([False, True]))
    for p, q in zip(net.parameters(), alone.parameters()):
        torch.testing.assert_close(p[1], q[1], rtol=0, atol=0)
