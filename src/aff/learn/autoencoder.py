"""The autoencoder of paper section 3: object features -> a few latent dimensions.

``layer_widths(n_inputs, bottleneck)`` gives the encoder widths: from the input size the
width is halved, rounding down, for as long as the half is still above the bottleneck;
then comes the bottleneck. 43 -> 21 -> 10 -> 5 -> 3 for bottleneck 3, 43 -> 21 -> 10 -> 5
-> 2 for 2, 43 -> 21 -> 10 -> 5 for 5. The decoder mirrors the encoder. Hidden layers use
``activation``; the bottleneck and the output layer are linear.

``AutoencoderEmbedding`` (scikit-learn style) standardises its input with the statistics
of the data it is fitted on (constant columns get scale 1), holds out ``val_fraction``
of it for early stopping (the best validation epoch's weights are kept) and trains on
mean squared reconstruction error of the standardised features. ``history_`` has one
(epoch, train_loss, val_loss) per epoch. Training is repeatable on CPU: seeded
initialisation and shuffling, deterministic algorithms (torch's thread count is the
process's: ``aff.apps.stage_app`` sets it from the job's threads).
``save`` writes a dict of the state dict, the scaler and the constructor parameters,
loadable with ``torch.load(path, weights_only=True)``; ``load`` rebuilds the model.

``object_set`` (``inputs.object_set``) is a constructor parameter, saved with the model:
``fit``, ``transform`` and ``reconstruct`` take initial-feature states in contract order
(43 columns for 18 bins) and apply ``aff.learn.inputs.object_view`` themselves, so the
network's input width is the set's (37 for ``shape``); ``reconstruct`` returns the view.
``load(path, object_set=...)`` refuses a model fitted on another object set.
"""

from __future__ import annotations

import os
import sys

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from aff.data.atomic import atomic_path
from aff.learn.inputs import check_object_set, object_state_view

ACTIVATIONS = {"relu": nn.ReLU, "tanh": nn.Tanh, "elu": nn.ELU, "sigmoid": nn.Sigmoid}
_FORMAT = "aff.AutoencoderEmbedding/1"


def layer_widths(n_inputs: int, bottleneck: int) -> list[int]:
    """Encoder widths from the input to the bottleneck, both included."""
    if not 1 <= bottleneck < n_inputs:
        raise ValueError(f"bottleneck = {bottleneck}: expected an integer in [1, {n_inputs - 1}] "
                         f"(below the {n_inputs} input features)")
    widths = [n_inputs]
    while widths[-1] // 2 > bottleneck:
        widths.append(widths[-1] // 2)
    return widths + [bottleneck]


def _stack(widths: list[int], activation: str) -> nn.Sequential:
    layers: list[nn.Module] = []
    for i, (n_in, n_out) in enumerate(zip(widths[:-1], widths[1:])):
        layers.append(nn.Linear(n_in, n_out))
        if i < len(widths) - 2:
            layers.append(ACTIVATIONS[activation]())
    return nn.Sequential(*layers)


def _flat_parameters(module: nn.Module) -> nn.Parameter:
    """One parameter holding all of ``module``'s, which become views of it, with one gradient
    buffer that their gradients accumulate into: the optimiser then updates one tensor instead
    of one per weight and bias (16 at the paper's bottleneck), whose loop was nearly half of a
    training step on a network this small. Adam and SGD are elementwise, so the weights are
    bit for bit those of updating each tensor apart."""
    params = list(module.parameters())
    flat = nn.Parameter(torch.cat([p.detach().reshape(-1) for p in params]))
    flat.grad = torch.zeros_like(flat)
    start = 0
    for p in params:
        end = start + p.numel()
        p.data = flat.data[start:end].view_as(p)
        p.grad = flat.grad[start:end].view_as(p)
        start = end
    return flat


class _Network(nn.Module):
    def __init__(self, widths: list[int], activation: str):
        super().__init__()
        self.encoder = _stack(widths, activation)
        self.decoder = _stack(widths[::-1], activation)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.decoder(self.encoder(x))


class AutoencoderEmbedding:
    def __init__(self, bottleneck: int = 3, activation: str = "relu", optimizer: str = "adam", lr: float = 1e-3,
                 weight_decay: float = 0.0, batch_size: int = 256, max_epochs: int = 300, patience: int = 15,
                 min_delta: float = 0.0, val_fraction: float = 0.1, seed: int = 0, object_set: str = "all",
                 progress: bool = True):
        self.bottleneck = bottleneck
        self.activation = activation
        self.optimizer = optimizer
        self.lr = lr
        self.weight_decay = weight_decay
        self.batch_size = batch_size
        self.max_epochs = max_epochs
        self.patience = patience
        self.min_delta = min_delta
        self.val_fraction = val_fraction
        self.seed = seed
        self.object_set = object_set
        self.progress = progress

    def get_params(self) -> dict:
        return {k: getattr(self, k) for k in ("bottleneck", "activation", "optimizer", "lr", "weight_decay",
                                              "batch_size", "max_epochs", "patience", "min_delta",
                                              "val_fraction", "seed", "object_set")}

    def fit(self, X: np.ndarray) -> "AutoencoderEmbedding":
        X = np.asarray(X, dtype=np.float64)
        self.n_features_in_ = X.shape[1] if X.ndim == 2 else 0
        X = object_state_view(X, self.object_set)
        if self.activation not in ACTIVATIONS:
            raise ValueError(f"activation {self.activation!r} unknown; expected one of {list(ACTIVATIONS)}")
        if self.optimizer not in ("adam", "sgd"):
            raise ValueError(f"optimizer {self.optimizer!r} unknown; expected 'adam' or 'sgd'")
        n_val = int(round(self.val_fraction * len(X)))
        if n_val < 1 or len(X) - n_val < 1:
            raise ValueError(f"{len(X)} rows with val_fraction {self.val_fraction}: expected at least one "
                             "training and one validation row")
        self.widths_ = layer_widths(X.shape[1], self.bottleneck)
        self.mean_ = X.mean(axis=0)
        scale = X.std(axis=0)
        self.scale_ = np.where(scale > 0, scale, 1.0)

        torch.use_deterministic_algorithms(True)
        torch.manual_seed(self.seed)
        generator = torch.Generator().manual_seed(self.seed)
        data = self._standardised(X, view=False)
        order = torch.randperm(len(data), generator=generator)
        val, train = data[order[:n_val]], data[order[n_val:]]

        self.module_ = _Network(self.widths_, self.activation)
        flat = _flat_parameters(self.module_)
        optim_cls = torch.optim.Adam if self.optimizer == "adam" else torch.optim.SGD
        optim = optim_cls([flat], lr=self.lr, weight_decay=self.weight_decay)
        loss_fn = nn.MSELoss()
        best, best_state, waited = np.inf, None, 0
        self.history_ = []
        bar = tqdm(range(1, self.max_epochs + 1), desc="autoencoder", unit="epoch", file=sys.stderr,
                   disable=not self.progress)
        for epoch in bar:
            self.module_.train()
            total = 0.0
            for idx in torch.randperm(len(train), generator=generator).split(self.batch_size):
                batch = train[idx]
                flat.grad.zero_()  # in place: the parameters' gradients are views of it
                loss = loss_fn(self.module_(batch), batch)
                loss.backward()
                optim.step()
                total += loss.item() * len(idx)
            train_loss, val_loss = total / len(train), self._loss(val)
            self.history_.append((epoch, train_loss, val_loss))
            bar.set_postfix(train=f"{train_loss:.4f}", val=f"{val_loss:.4f}", refresh=False)
            if val_loss < best - self.min_delta:
                best, waited = val_loss, 0
                best_state = {k: v.detach().clone() for k, v in self.module_.state_dict().items()}
            else:
                waited += 1
                if waited >= self.patience:
                    break
        bar.close()
        if best_state is None:  # every epoch's validation loss was NaN or infinite: training diverged
            raise ValueError(f"autoencoder: no epoch of {epoch} gave a finite validation loss (the last: {val_loss}); "
                             f"expected a training that converges: a lower ae.lr than {self.lr}")
        self.module_.load_state_dict(best_state)
        self.module_.eval()
        return self

    def _standardised(self, X: np.ndarray, view: bool = True) -> torch.Tensor:
        X = np.asarray(X, dtype=np.float64)
        if view:
            if X.ndim != 2 or X.shape[1] != self.n_features_in_:
                raise ValueError(f"expected an array of shape (n, {self.n_features_in_}), got {X.shape}")
            X = object_state_view(X, self.object_set)
        if X.ndim != 2 or X.shape[1] != self.widths_[0]:
            raise ValueError(f"expected an array of shape (n, {self.widths_[0]}), got {X.shape}")
        return torch.as_tensor((X - self.mean_) / self.scale_, dtype=torch.float32)

    @torch.no_grad()
    def _loss(self, data: torch.Tensor) -> float:
        self.module_.eval()
        return nn.functional.mse_loss(self.module_(data), data).item()

    @torch.no_grad()
    def transform(self, X: np.ndarray) -> np.ndarray:
        """Latent codes, shape (n, bottleneck)."""
        return self.module_.encoder(self._standardised(X)).numpy().astype(np.float64)

    @torch.no_grad()
    def reconstruct(self, X: np.ndarray) -> np.ndarray:
        """Reconstruction of the object view, in its feature units."""
        out = self.module_(self._standardised(X)).numpy().astype(np.float64)
        return out * self.scale_ + self.mean_

    def save(self, path: str | os.PathLike) -> None:
        blob = {
            "format": _FORMAT,
            "params": self.get_params(),
            "widths": list(self.widths_),
            "n_features_in": int(self.n_features_in_),
            "scaler_mean": torch.as_tensor(self.mean_),
            "scaler_scale": torch.as_tensor(self.scale_),
            # clones: after ``fit`` the weights are views of one training buffer, saved whole otherwise
            "state_dict": {k: v.clone() for k, v in self.module_.state_dict().items()},
        }
        # into an open file: given a path, torch names the archive inside after it, here the
        # temporary name, so the same model would be other bytes on every save
        with atomic_path(path) as tmp, open(tmp, "wb") as f:
            torch.save(blob, f)

    @classmethod
    def load(cls, path: str | os.PathLike, object_set: str | None = None) -> "AutoencoderEmbedding":
        """The model saved at ``path``; with ``object_set``, a ConfigError unless it was fitted on that set."""
        blob = torch.load(path, weights_only=True)
        if blob.get("format") != _FORMAT:
            raise ValueError(f"{path}: not an autoencoder file (format {blob.get('format')!r}, expected {_FORMAT!r})")
        model = cls(**blob["params"])
        if object_set is not None:
            check_object_set(model.object_set, object_set, f"the autoencoder {path}")
        model.widths_ = list(blob["widths"])
        model.n_features_in_ = int(blob.get("n_features_in", model.widths_[0]))
        model.mean_ = blob["scaler_mean"].numpy()
        model.scale_ = blob["scaler_scale"].numpy()
        model.module_ = _Network(model.widths_, model.activation)
        model.module_.load_state_dict(blob["state_dict"])
        model.module_.eval()
        return model
