"""The training reference against a real export (training/tests/make_export.sh makes it; CTest
passes its folder in MASKFARM_TRAINING_EXPORT and the binary in MASKFARM)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

try:
    import numpy as np
    import torch
except ImportError as missing:  # reported as a skip by CTest (exit code 77); CI must have torch
    print(f"maskfarm test skipped: {missing} (scripts/install-deps.sh --tests installs python3-torch)")
    sys.exit(1 if os.environ.get("CI") == "true" else 77)

import model as tmn
from dataset import HISTORY, RECENT, LabelDataset, SequenceBatches, collate_unique, history_rows
from frames import AGAINST_STILL, CENTRE_X, IMAGE_CHANNELS, MOTION_STATS, STATS_PER_CLASS
from train import weighted_loss

DATA = os.environ.get("MASKFARM_TRAINING_EXPORT", "")
EXPORT = os.path.join(DATA, "export")
MASKFARM = os.environ.get("MASKFARM", "maskfarm")
SEQUENCE = os.path.join(DATA, "dataset", "two-class")


def setUpModule():
    if not os.path.isfile(os.path.join(EXPORT, "export.json")):
        raise RuntimeError(f"{EXPORT}/export.json: missing (CTest's fixture training_export makes it)")


class DatasetTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dataset = LabelDataset([EXPORT], flip=True, seed=1)
        with open(os.path.join(EXPORT, "two-class.json")) as f:
            cls.two = json.load(f)

    def test_samples_match_the_export(self):
        d = self.dataset
        self.assertEqual(d.classes, ["dynamic", "car", "person"])
        self.assertEqual(len(d), 2 * 90)
        two = [i for i, (s, _) in enumerate(d.items) if d.sequences[s].name == "two-class"]
        for index in two[::7]:
            sample = d[index]
            k = d.items[index][1]
            rows = sample["rows"].numpy()
            self.assertEqual(sample["images"].shape, (HISTORY + 1, IMAGE_CHANNELS + 3, 48, 64))
            self.assertEqual(sample["images"].dtype, torch.uint8)
            self.assertEqual(sample["stats"].shape, (HISTORY + 1, STATS_PER_CLASS * 3))
            self.assertEqual(rows[-1], k)  # the 49 + 1 rule: earlier rows, then k
            self.assertTrue((rows[:-1] <= k).all())
            if k >= HISTORY:
                self.assertEqual(len(set(rows[:-1])), HISTORY)
                self.assertTrue((np.diff(rows[:-1]) > 0).all() and (rows[:-1] < k).all())
                self.assertEqual(rows[-1 - RECENT:-1].tolist(), list(range(k - RECENT, k)))
            labels = self.two["labels"][k]
            self.assertEqual(sample["target"].tolist(), [0.0, float(labels[1]), float(labels[2])])
            # "dynamic" is absent from two-class: no loss on it; the others are evidence.
            self.assertEqual(sample["weight"].tolist(), [0.0, 1.0, 1.0])
            self.assertEqual(sample["ages"][-1, 0].item(), 0.0)

    def test_the_motion_against_a_still_surface_marks_an_object_while_it_moves(self):
        # late-mover's object stands, then walks (its oracle.txt: 1 = it moves at that frame). The
        # camera's motion fit on the background explains a still object's image motion, not a
        # moving one's.
        d = self.dataset
        late = next(s for s in d.sequences if s.name == "late-mover")
        with open(os.path.join(DATA, "dataset", "late-mover", "oracle.txt")) as f:
            moves = np.array([int(line.split()[1]) for line in f if not line.startswith("#")], bool)
        self.assertEqual(len(moves), len(late.stats))
        self.assertTrue(moves.any() and (~moves).any())
        column = d.classes.index("dynamic") * STATS_PER_CLASS + AGAINST_STILL
        residual = late.stats[1:, column]  # row 0 has no row before it
        moving, still = np.median(residual[moves[1:]]), np.median(residual[~moves[1:]])
        self.assertGreater(moving, 2 * still, f"median motion against a still surface: moving {moving}, still {still}")

    def test_flips_mirror_images_and_centres(self):
        d = self.dataset
        flipped = next(i for i in range(len(d)) if d.draw(i)[2])
        s, rows, _ = d.draw(flipped)
        sample = d[flipped]
        original = torch.from_numpy(d.sequences[s].images[rows])
        self.assertTrue(torch.equal(sample["images"], torch.flip(original, dims=[3])))
        centres = d.sequences[s].stats[rows][:, CENTRE_X::STATS_PER_CLASS]
        self.assertTrue(np.allclose(sample["stats"][:, CENTRE_X::STATS_PER_CLASS].numpy(), 1.0 - centres))

    def test_speed_scales_a_batchs_motion_stats_alone_and_by_one_factor(self):
        plain = self.dataset.subset({"two-class", "late-mover"}, flip=False, seed=3)
        fast = self.dataset.subset({"two-class", "late-mover"}, flip=False, seed=3, speed=1.5)
        motion = np.zeros(STATS_PER_CLASS, bool)
        motion[list(MOTION_STATS)] = True
        motion = np.tile(motion, len(plain.classes))
        factors = []
        for indices in list(SequenceBatches(plain, 16, seed=2))[:6]:
            before = collate_unique(plain, indices)["stats"].numpy()
            after = collate_unique(fast, indices)["stats"].numpy()
            self.assertTrue(np.array_equal(before[:, ~motion], after[:, ~motion]))
            moving = np.abs(before[:, motion]) > 1e-3
            ratio = np.unique(np.round(after[:, motion][moving] / before[:, motion][moving], 4))
            self.assertEqual(len(ratio), 1, ratio)  # one factor for the whole batch
            factors.append(float(ratio[0]))
            self.assertTrue(np.array_equal(after, collate_unique(fast, indices)["stats"].numpy()))
        self.assertTrue(all(1 / 1.5 - 1e-3 <= f <= 1.5 + 1e-3 for f in factors), factors)
        self.assertGreater(len(set(factors)), 1, factors)  # another batch, another camera speed

    def test_the_papers_draw_is_kept(self):
        rng = np.random.default_rng(5)
        rows = history_rows(200, rng, recent=0)
        self.assertEqual(len(set(rows[:-1])), HISTORY)
        # Uniform over 200 rows, 49 of them leave most of the last 16 out.
        self.assertLess(len(set(range(184, 200)) & set(rows.tolist())), 12)

    def test_batches_hold_one_sequence_and_each_frame_once(self):
        d = self.dataset
        for indices in list(SequenceBatches(d, 16, seed=2))[:4]:
            self.assertEqual(len({d.items[i][0] for i in indices}), 1)
            batch = collate_unique(d, indices)
            self.assertEqual(batch["where"].shape, (len(indices), HISTORY + 1))
            self.assertLessEqual(batch["images"].shape[0], 90 * 2)
            for j, i in enumerate(indices):  # the batch's frames are the samples' frames
                self.assertTrue(torch.equal(batch["images"][batch["where"][j]], d[i]["images"]))


class TrainingTest(unittest.TestCase):
    def test_a_few_steps_lower_the_loss(self):
        torch.manual_seed(0)
        d = LabelDataset([EXPORT], flip=False, seed=0)
        batch = collate_unique(d, next(iter(SequenceBatches(d, 32, seed=0))))
        net = tmn.TemporalMaskingNet(d.classes)
        optimiser = torch.optim.Adam(net.parameters(), lr=3e-3)
        losses = []
        # The loss sits near the mean's (about 0.59) for the first 15-30 steps, as many as the
        # initialisation decides (seeds 0-3 measured on two exports), then falls well below it.
        for _ in range(40):
            loss, _ = weighted_loss(net(batch["images"], batch["stats"], batch["where"], batch["ages"]), batch)
            optimiser.zero_grad()
            loss.backward()
            optimiser.step()
            losses.append(float(loss))
        self.assertLess(losses[-1], 0.5 * losses[0], losses)
        # What predict.py sees: the same batch in eval mode fits as well (batch statistics, as
        # batch norm's, would make the network fit its batches and nothing else).
        net.eval()
        with torch.no_grad():
            loss, _ = weighted_loss(net(batch["images"], batch["stats"], batch["where"], batch["ages"]), batch)
        self.assertLess(float(loss), 0.5 * losses[0], (float(loss), losses))

    def test_train_and_predict_give_a_mask_maskfarm_slam_accepts(self):
        with tempfile.TemporaryDirectory() as tmp:
            models = {}
            for inputs in ([], ["--no-images"]):
                with self.subTest(inputs=inputs):
                    models[bool(inputs)] = self.train_and_predict(tmp, inputs)
            with self.subTest("an ensemble"):
                self.ensemble(tmp, models[False], models[True])

    def test_seeds_train_side_by_side_what_each_seed_trains_alone(self):
        with tempfile.TemporaryDirectory() as tmp:
            both = os.path.join(tmp, "both.pt")
            self.train(both, ["--epochs", "1", "--no-images", "--seeds", "3,4"])
            alone = os.path.join(tmp, "alone.pt")
            self.train(alone, ["--epochs", "1", "--no-images", "--seed", "4", "--threads", "1"])
            first, second, single = (torch.load(os.path.join(tmp, n)) for n in ("both.pt", "both.seed4.pt", "alone.pt"))
            self.assertEqual((first["seed"], second["seed"]), (3, 4))
            self.assertTrue(all(torch.equal(second["state"][k], single["state"][k]) for k in single["state"]))
            self.assertFalse(all(torch.equal(first["state"][k], single["state"][k]) for k in single["state"]))
            refused = subprocess.run([sys.executable, os.path.join(HERE, "..", "train.py"), EXPORT, "--out", both,
                                      "--seeds", "1,x"], capture_output=True, text=True)
            self.assertEqual(refused.returncode, 2)
            self.assertIn("--seeds: 1,x", refused.stderr)

    def train(self, out, args):
        subprocess.run([sys.executable, os.path.join(HERE, "..", "train.py"), EXPORT, "--out", out,
                        "--batch", "32", "--validation", "late-mover"] + args, check=True)

    def predict(self, model_path, mask, args=(), check=True):
        return subprocess.run([sys.executable, os.path.join(HERE, "..", "predict.py"), model_path, SEQUENCE, mask,
                               "--maskfarm", MASKFARM] + list(args), check=check, capture_output=True, text=True)

    def train_and_predict(self, tmp, inputs):
        name = "stats" if inputs else "images"
        model_path = os.path.join(tmp, name + ".pt")
        self.train(model_path, ["--epochs", "2"] + inputs)
        saved = torch.load(model_path)
        self.assertEqual(saved["config"]["images"], not inputs)
        self.assertEqual(saved["validation_sequences"], ["late-mover"])
        self.assertEqual(len(saved["curves"]["train"]), 2)
        self.assertTrue(os.path.getsize(os.path.join(tmp, name + ".loss.png")) > 0)
        mask = os.path.join(tmp, name + ".mask.txt")
        self.predict(model_path, mask)
        with open(mask) as f:
            columns = json.loads(f.readline())
        self.assertEqual(len(columns), 2)  # car, person: the sequence's own order
        self.assertTrue(all(len(c) == 90 and set(c) <= {"0", "1"} for c in columns))
        run = subprocess.run([MASKFARM, "slam", "--sequence", SEQUENCE, "--mask", mask, "--out",
                              os.path.join(tmp, "traj.txt"), "--json"], capture_output=True, text=True)
        self.assertEqual(run.returncode, 0, run.stderr)
        self.assertEqual(json.loads(run.stdout.splitlines()[-1])["frames"], 90)
        return model_path

    def ensemble(self, tmp, images_model, stats_model):
        def probabilities(name, models):
            path = os.path.join(tmp, name + ".json")
            self.predict(models[0], os.path.join(tmp, name + ".txt"),
                         [a for m in models[1:] for a in ("--also", m)] + ["--probabilities", path])
            with open(path) as f:
                return np.array(json.load(f)["rows"])
        alone = probabilities("alone", [images_model])
        self.assertTrue(np.array_equal(probabilities("itself", [images_model] * 3), alone))
        other = probabilities("other", [stats_model])
        self.assertFalse(np.array_equal(alone, other))
        # Of three, the median: with two the same, theirs.
        self.assertTrue(np.array_equal(probabilities("median", [stats_model, images_model, stats_model]), other))
        # --members: each model's own mask beside the ensemble's, as that model alone writes it.
        pair = os.path.join(tmp, "pair.txt")
        self.predict(images_model, pair, ["--also", stats_model, "--members"])
        for member, alone_mask in (("pair.member0.txt", "alone.txt"), ("pair.member1.txt", "other.txt")):
            with open(os.path.join(tmp, member)) as f, open(os.path.join(tmp, alone_mask)) as g:
                self.assertEqual(f.read(), g.read(), member)
        # A model of other classes is no member: one line naming it, nothing written.
        person = os.path.join(tmp, "person.pt")
        self.train(person, ["--epochs", "1", "--max-steps", "2", "--no-images", "--classes", "person"])
        mask = os.path.join(tmp, "refused.txt")
        refused = self.predict(images_model, mask, ["--also", person], check=False)
        self.assertEqual(refused.returncode, 1)
        self.assertIn(person, refused.stderr)
        self.assertIn("not one ensemble", refused.stderr)
        self.assertEqual(len(refused.stderr.strip().splitlines()), 1, refused.stderr)
        self.assertFalse(os.path.exists(mask))

if __name__ == "__main__":
    unittest.main()
