"""The Temporal Masking Network (the paper, Sec. 3.1 and its supplementary), small enough to train
from scratch on a CPU: a per-frame encoder of the image with the class masks as extra channels,
an LSTM encoder over a sample's earlier rows, an LSTM decoder step on its last row, and one
sigmoid per class for that row ("mask it"). The paper's encoder is a pretrained ResNet-50; no
pretrained weights are reachable here, so this one is a four-layer CNN (docs/training.md).
"""
import torch
from torch import nn

from dataset import RECENT
from frames import IMAGE_CHANNELS, STATS_PER_CLASS


class FrameEncoder(nn.Module):
    """(N, IMAGE_CHANNELS + C, 48, 64) uint8 -> (N, features)."""

    def __init__(self, classes, features=64):
        super().__init__()
        channels = IMAGE_CHANNELS + classes

        # Group norm, not batch norm: a batch holds the samples of one sequence, and batch
        # statistics would make the features relative to that sequence (measured: a network
        # with batch norm that fit its training scenes predicted 0 everywhere in eval mode).
        def block(i, o, k):
            return [nn.Conv2d(i, o, k, stride=2, padding=k // 2), nn.GroupNorm(4, o), nn.ReLU(inplace=True)]

        self.layers = nn.Sequential(*block(channels, 16, 5), *block(16, 32, 3), *block(32, 64, 3),
                                    *block(64, features, 3), nn.AdaptiveAvgPool2d(1), nn.Flatten())

    def forward(self, images):
        return self.layers(images.float() / 255.0)


class TemporalMaskingNet(nn.Module):
    def __init__(self, classes, features=64, hidden=64, recent=RECENT, images=True):
        super().__init__()
        self.classes = list(classes)
        self.features, self.hidden = features, hidden
        self.recent = recent  # how its samples were drawn (dataset.RECENT), for predict.py
        # images=False: the LSTM sees the per-class stats alone, no frame encoder (a CNN from
        # scratch on 16 scenes can learn the scenes themselves; docs/training.md).
        count = len(self.classes)
        self.encoder = FrameEncoder(count, features) if images else None
        step = (features if images else 0) + STATS_PER_CLASS * count + 1  # image features, per class stats, age
        self.temporal_encoder = nn.LSTM(step, hidden, batch_first=True)
        self.temporal_decoder = nn.LSTM(step, hidden, batch_first=True)
        self.head = nn.Linear(hidden, count)

    def forward(self, images, stats, where, ages):
        """images/stats: the batch's distinct frames; where (B, T): each sample's rows among them;
        ages (B, T, 1). Returns (B, C) logits for each sample's last row."""
        frames = torch.cat([self.encoder(images), stats], 1) if self.encoder is not None else stats
        steps = torch.cat([frames[where], ages], 2)
        _, state = self.temporal_encoder(steps[:, :-1])
        out, _ = self.temporal_decoder(steps[:, -1:], state)
        return self.head(out[:, 0])

    def config(self):
        return {"classes": self.classes, "features": self.features, "hidden": self.hidden, "recent": self.recent,
                "images": self.encoder is not None}


def save(model, path, extra):
    torch.save({"config": model.config(), "state": model.state_dict(), **extra}, path)


def load(path):
    saved = torch.load(path, map_location="cpu")
    config = saved["config"]
    if "recent" not in config:
        raise ValueError(f"{path}: a model of an older training/ (frames without motion): train it again")
    model = TemporalMaskingNet(config["classes"], config["features"], config["hidden"], config["recent"],
                               config.get("images", True))
    saved_step = saved["state"]["temporal_encoder.weight_ih_l0"].shape[1]
    step = model.temporal_encoder.input_size
    if saved_step != step:  # a model of another training/, with other stats per frame
        raise ValueError(f"{path}: its frames have {saved_step} inputs, this training/ gives {step}: train it again")
    model.load_state_dict(saved["state"])
    model.eval()
    return model, saved
