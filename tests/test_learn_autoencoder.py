"""Autoencoder: layer widths, reconstruction of a 2-D manifold, determinism, persistence."""

import copy

import numpy as np
import pytest
import torch

from aff.learn.autoencoder import AutoencoderEmbedding, _flat_parameters, _Network, layer_widths

FAST = dict(batch_size=64, max_epochs=60, patience=10, lr=3e-3, progress=False)


@pytest.mark.parametrize("n, b, widths", [
    (43, 3, [43, 21, 10, 5, 3]), (43, 2, [43, 21, 10, 5, 2]), (43, 5, [43, 21, 10, 5]),
    (43, 4, [43, 21, 10, 5, 4]), (43, 42, [43, 42]), (79, 3, [79, 39, 19, 9, 4, 3]),
])
def test_layer_widths_halve_down_to_the_bottleneck(n, b, widths):
    assert layer_widths(n, b) == widths


@pytest.mark.parametrize("b", [0, 43, 50])
def test_layer_widths_reject_a_bottleneck_not_below_the_input(b):
    with pytest.raises(ValueError, match=f"bottleneck = {b}"):
        layer_widths(43, b)


def manifold(n=800, seed=0) -> np.ndarray:
    """Points on a smooth 2-D surface embedded nonlinearly in 43 dimensions."""
    t = np.random.default_rng(seed).uniform(-1, 1, (n, 2))
    basis = np.random.default_rng(42).normal(size=(6, 43))  # the same surface for every sample
    lifted = np.column_stack([t, np.sin(2 * t[:, :1]), np.cos(2 * t[:, 1:]), t[:, :1] * t[:, 1:], t[:, :1] ** 2])
    return lifted @ basis


@pytest.fixture(scope="module")
def fitted():
    X = manifold()
    return X, AutoencoderEmbedding(bottleneck=2, seed=0, **FAST).fit(X)


def test_reconstructs_a_2d_manifold_far_better_than_the_mean(fitted):
    X, model = fitted
    test = manifold(300, seed=1)
    mse_model = ((model.reconstruct(test) - test) ** 2).mean()
    mse_mean = ((X.mean(axis=0) - test) ** 2).mean()
    assert mse_model < 0.1 * mse_mean
    assert model.transform(test).shape == (300, 2)


def test_loss_history_and_early_stopping_keep_the_best_epoch(fitted):
    X, model = fitted
    epochs, train, val = map(np.array, zip(*model.history_))
    assert list(epochs) == list(range(1, len(epochs) + 1))
    assert train[-1] < train[0] and val.min() < val[0]
    # the kept weights are those of the best validation epoch
    assert model._loss(model._standardised(X)) < val[0]


def test_same_seed_same_model_and_save_load(fitted, tmp_path):
    X, model = fitted
    again = AutoencoderEmbedding(bottleneck=2, seed=0, **FAST).fit(X)
    for a, b in zip(model.module_.state_dict().values(), again.module_.state_dict().values()):
        assert torch.equal(a, b)
    other = AutoencoderEmbedding(bottleneck=2, seed=1, **FAST).fit(X)
    assert not np.array_equal(other.transform(X[:10]), model.transform(X[:10]))

    model.save(tmp_path / "autoencoder.pt")
    again.save(tmp_path / "again.pt")  # the same model saved again: the same bytes
    assert (tmp_path / "again.pt").read_bytes() == (tmp_path / "autoencoder.pt").read_bytes()
    blob = torch.load(tmp_path / "autoencoder.pt", weights_only=True)
    assert set(blob) >= {"state_dict", "scaler_mean", "scaler_scale", "params", "widths"}
    back = AutoencoderEmbedding.load(tmp_path / "autoencoder.pt")
    np.testing.assert_array_equal(back.transform(X[:50]), model.transform(X[:50]))
    assert back.get_params() == model.get_params()


def test_constant_columns_are_standardised_without_nan():
    X = manifold(200)
    X[:, 0] = 1.0  # e.g. initial visibility, always 1
    model = AutoencoderEmbedding(bottleneck=3, max_epochs=3, progress=False).fit(X)
    assert np.isfinite(model.transform(X)).all()


@pytest.mark.parametrize("optimizer", [torch.optim.Adam, torch.optim.SGD])
def test_one_flat_parameter_trains_bit_for_bit_like_separate_ones(optimizer):
    torch.manual_seed(0)
    apart = _Network([6, 3, 2], "relu")
    start = copy.deepcopy(apart)
    flat_net = copy.deepcopy(apart)
    flat = _flat_parameters(flat_net)
    optims = optimizer(apart.parameters(), lr=0.01), optimizer([flat], lr=0.01)
    for batch in torch.randn(5, 8, 6, generator=torch.Generator().manual_seed(1)):
        optims[0].zero_grad()
        flat.grad.zero_()
        for net, optim in zip((apart, flat_net), optims):
            torch.nn.functional.mse_loss(net(batch), batch).backward()
            optim.step()
    for a, b, before in zip(apart.parameters(), flat_net.parameters(), start.parameters()):
        assert torch.equal(a, b)
        assert not torch.equal(b, before)  # the views' gradients reached the flat optimiser


def test_a_training_that_diverges_is_named_with_the_learning_rate():
    X = np.random.default_rng(0).normal(size=(200, 43))
    with pytest.raises(ValueError, match=r"no epoch of \d+ gave a finite validation loss .*a lower ae.lr than 100000000.0"):
        AutoencoderEmbedding(bottleneck=3, optimizer="sgd", lr=1e8, max_epochs=5, patience=2, progress=False).fit(X)
