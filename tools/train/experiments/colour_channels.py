#!/usr/bin/python3
"""Experiment, not part of the pipeline: would colour channels beside pool5 let the head follow colour words?

    /usr/bin/python3 tools/train/experiments/colour_channels.py [--colour] [--colour-lr-gain G]
        [--embed-lr-gain G] -- DIR --out OUT --init MODEL [train.py's options]

Runs tools/train/train.py unchanged but for three things: with --colour each frame's per-region colour
descriptor (tools/train/probe_attributes.py: 22 hue and grey shares per region) is appended to its pool5
features, and a colour term W_c C_i (W_c starting at 0, so the --init model's function at the start) is added
inside V_i = tanh(W_i F_i + W_c C_i + b_i); W_c learns at G x the rate (--colour-lr-gain) and the word
embeddings at their own gain (--embed-lr-gain), since both start where they can do nothing. The engine
cannot run such a head (the model format has no colour term), so instead of a model file it writes OUT.pt
(the state dict) and OUT.groups.json: the validation numbers (type, attention at the calibrated temperature)
for intent wrong_region (K-I1, F-I1), intent spatial (K-I2, F-I2) and the standard cases apart.

The question it answers (models/README.md, "A model that listens"): tools/train/probe_attributes.py shows that
pool5 hardly knows the colour of a drink or a gear; does giving the head the colour close the gap, before the
engine, the cache and the format are changed for it? Run it with and without --colour, the same gains, as
the control.
"""
import argparse
import json
import os
import sys
import types

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
sys.path.insert(0, os.path.dirname(os.path.dirname(HERE)))
import dataset  # noqa: E402
import probe_attributes  # noqa: E402
import train  # noqa: E402
from h2rat_py import model as h2m  # noqa: E402

# The descriptor's shares lie in [0, 1]; train.py divides the features by pool5's rms (18.57 on the 260-seed
# set's training frames), so they are stored at 3 x that: a region of one colour then reads 3 after scaling.
COLOUR_SCALE = 18.57 * 3.0
GROUPS = {"intent wrong_region": lambda s: s.case in ("K-I1", "F-I1"),
          "intent spatial": lambda s: s.case in ("K-I2", "F-I2"),
          "standard": lambda s: not dataset.is_intent_case(s.case)}


class Experiment:
    def __init__(self, colour, colour_lr_gain, embed_lr_gain):
        self.colour, self.colour_lr_gain, self.embed_lr_gain = colour, colour_lr_gain, embed_lr_gain
        self.parts, self.net, self.scale, self.folded = [], None, 1.0, False

    def install(self, torch):
        """Wraps the train.py functions the experiment changes."""
        exp = self
        pairs_init, initialised, evaluate, adam = train.Pairs.__init__, train.initialised_from, train.evaluate, torch.optim.Adam

        def pairs_init_colour(part, torch_, directory, samples, pairs, vocabulary, cache):
            pairs_init(part, torch_, directory, samples, pairs, vocabulary, cache)
            exp.parts.append((samples, pairs, vocabulary, cache, directory))
            if exp.colour:
                frames = sorted({s.frame for s in samples})
                col = np.stack([probe_attributes.colour_descriptor(os.path.join(directory, f)) for f in frames])
                part.features = torch.cat([part.features, torch.from_numpy(col * COLOUR_SCALE).half()], dim=2)

        def rms(part):
            r = exp.pool5_rms(part)
            exp.scale = 1.0 / r
            return r

        def initialised_colour(torch_, h2m_, initial, vocabulary, scale, args):
            net = initialised(torch_, h2m_, initial, vocabulary, scale, args)
            if exp.colour:
                net.colour_proj = torch.nn.Linear(probe_attributes.HUE_BINS + 4, net.image_proj.out_features, bias=False)
                torch.nn.init.zeros_(net.colour_proj.weight)
                net.encode_frame = types.MethodType(
                    lambda self, f: torch.tanh(self.image_proj(f[..., :512]) + self.colour_proj(f[..., 512:])), net)
            exp.net = net
            return net

        def evaluate_folding(torch_, net, part, border, scale, *a, **kw):
            # train.py folds the feature scale into W_i and checks the answers on raw features (scale 1): the
            # colour term is folded the same way first.
            if exp.colour and scale == 1.0 and not exp.folded:
                with torch.no_grad():
                    net.colour_proj.weight.mul_(exp.scale)
                exp.folded = True
            return evaluate(torch_, net, part, border, scale, *a, **kw)

        def adam_with_gains(params, lr, **kw):
            params = list(params)
            gain = {id(exp.net.embedding.weight): exp.embed_lr_gain}
            if exp.colour:
                gain[id(exp.net.colour_proj.weight)] = exp.colour_lr_gain
            groups = [{"params": [p for p in params if id(p) not in gain], "lr": lr}]
            for g in sorted(set(gain.values())):
                groups.append({"params": [p for p in params if gain.get(id(p)) == g], "lr": lr * g})
            return adam(groups, lr=lr, **kw)

        train.Pairs.__init__, train.Pairs.rms = pairs_init_colour, rms
        train.initialised_from, train.evaluate, torch.optim.Adam = initialised_colour, evaluate_folding, adam_with_gains
        h2m.save_model = self.report

    @staticmethod
    def pool5_rms(part):
        sample = part.features[:: max(1, len(part.features) // 256), :, :512].float()
        return float(sample.pow(2).mean().sqrt())

    def report(self, path, net, vocabulary, **_):
        """In place of the model file: the state dict and the validation numbers per group."""
        import torch
        samples, pairs, vocab, cache, directory = self.parts[1]  # the validation part (the fit part is first)
        result = {}
        for name, keep in GROUPS.items():
            part = train.Pairs(torch, directory, [s for s in samples if keep(s)], pairs, vocab, cache)
            result[name] = {k: round(x, 4) for k, x in train.evaluate(torch, net, part, 0, 1.0).items()}
            print(f"colour_channels: {name}: {len(part)} pairs, {result[name]}", file=sys.stderr)
        torch.save(net.state_dict(), path + ".pt")
        with open(path + ".groups.json", "w") as f:
            json.dump(result, f, indent=1)


def main():
    argv = sys.argv[1:]
    if "--" not in argv:
        sys.exit(__doc__)
    cut = argv.index("--")
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--colour", action="store_true")
    ap.add_argument("--colour-lr-gain", type=float, default=10.0)
    ap.add_argument("--embed-lr-gain", type=float, default=4.0)
    args = ap.parse_args(argv[:cut])
    import torch
    Experiment(args.colour, args.colour_lr_gain, args.embed_lr_gain).install(torch)
    return train.main(argv[cut + 1:])


if __name__ == "__main__":
    sys.exit(main())
