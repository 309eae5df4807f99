#!/usr/bin/python3
"""How well do generated reminders stand in for reminders written by people?

Measured against the human development set (columns case, reminder; default ../shared/reference/
dev-reminders.tsv beside the repository, or --dev FILE):

1. vocabulary coverage: the share of dev tokens (tools/h2rat_py/text.py tokens) that occur anywhere in
   --coverage-per-case generated reminders per case, by occurrence and by distinct word, with the words
   that are missing (those within a typo of a covered word are listed apart);
2. a generalisation proxy: text-only classifiers (multinomial logistic regression and naive Bayes on
   unigrams + bigrams, written here in numpy) trained on generated reminders only, scored on the dev set
   for the abnormal TYPE (4 classes) and the CASE (16 classes; "given the scenario" restricts the choice to
   the 8 cases of the reminder's scenario, which the model knows from the frame);
3. how many dev reminders are vague (no content word: only words the grammar itself uses in its shared
   vague/opener/closer/hedge phrases) and the accuracies with and without them;
4. leakage check: how many dev reminders the generator reproduces exactly (same tokens).

    /usr/bin/python3 tools/reminders/evaluate_on_dev.py [--dev FILE] [--seed 1] [--json] [--show-errors]
"""

import argparse
import json
import os
import sys

import numpy as np

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
import generate as gen  # noqa: E402

TYPES = ("wrong_action", "wrong_pose", "wrong_region", "wrong_spatial_relation")
GENERIC_SLOTS = ("VAGUE", "OPENER", "CLOSER", "SCOLD", "POLITE", "HEDGE", "SUBJ")


def default_dev_path():
    repo = os.path.dirname(os.path.dirname(_HERE))
    for p in (os.environ.get("H2RAT_DEV_REMINDERS"), os.path.join(repo, "shared/reference/dev-reminders.tsv"),
              os.path.join(repo, "../shared/reference/dev-reminders.tsv")):
        if p and os.path.exists(p):
            return os.path.abspath(p)
    return os.path.join(repo, "../shared/reference/dev-reminders.tsv")


def read_reminders_tsv(path, known_cases):
    rows = []
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\n").split("\t")
        if header[:2] != ["case", "reminder"]:
            raise ValueError(f"{path}: the first line must be the header 'case<TAB>reminder'")
        for lineno, line in enumerate(f, 2):
            line = line.rstrip("\n")
            if not line.strip():
                continue
            parts = line.split("\t")
            if len(parts) < 2 or not parts[1].strip():
                raise ValueError(f"{path}:{lineno}: expected 'case<TAB>reminder'")
            if parts[0] not in known_cases:
                raise ValueError(f"{path}:{lineno}: unknown case id '{parts[0]}'")
            rows.append((parts[0], parts[1]))
    if not rows:
        raise ValueError(f"{path}: no reminders")
    return rows


# ---- features: unigrams and bigrams of the engine's tokens ------------------------------------------------
def features(text):
    toks = gen.tokenize(text)
    padded = ["<s>"] + toks + ["</s>"]
    return toks + [a + " " + b for a, b in zip(padded, padded[1:])]


class FeatureSpace:
    def __init__(self, docs, min_count=2):
        counts = {}
        for d in docs:
            for f in set(d):
                counts[f] = counts.get(f, 0) + 1
        names = sorted(f for f, c in counts.items() if c >= min_count)
        self.index = {f: i for i, f in enumerate(names)}

    def matrix(self, docs):
        return SparseBinary(docs, self.index)


class SparseBinary:
    """Rows of 0/1 features stored as (row, column) pairs: a reminder has ~25 of ~5,000 features, so the
    products below cost milliseconds where a dense matrix would cost seconds."""

    def __init__(self, docs, index):
        rows, cols = [], []
        for r, d in enumerate(docs):
            for j in sorted({index[f] for f in d if f in index}):
                rows.append(r)
                cols.append(j)
        self.rows = np.array(rows, dtype=np.int64)
        self.cols = np.array(cols, dtype=np.int64)
        self.shape = (len(docs), len(index))

    def matmul(self, w):
        """self @ w for a (features, k) matrix."""
        out = np.zeros((self.shape[0], w.shape[1]), dtype=np.float64)
        if len(self.rows):
            # rows are stored in ascending order, so each row's entries are one contiguous run
            present, starts = np.unique(self.rows, return_index=True)
            out[present] = np.add.reduceat(w[self.cols], starts, axis=0)
        return out

    def t_matmul(self, g):
        """self.T @ g for a (rows, k) matrix."""
        return np.stack([np.bincount(self.cols, weights=g[self.rows, k], minlength=self.shape[1])
                         for k in range(g.shape[1])], axis=1)

    def select(self, mask):
        keep = np.flatnonzero(mask)
        remap = -np.ones(self.shape[0], dtype=np.int64)
        remap[keep] = np.arange(len(keep))
        sel = remap[self.rows] >= 0
        out = SparseBinary([], {})
        out.rows, out.cols, out.shape = remap[self.rows[sel]], self.cols[sel], (len(keep), self.shape[1])
        return out


def softmax(z):
    z = z - z.max(axis=1, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=1, keepdims=True)


def train_logreg(x, y, n_classes, l2=1e-3, steps=300, lr=0.05):
    """Multinomial logistic regression, full-batch Adam from zeros (deterministic)."""
    n, d = x.shape
    w = np.zeros((d, n_classes))
    b = np.zeros(n_classes)
    onehot = np.eye(n_classes)[y]
    m = [np.zeros_like(w), np.zeros_like(b)]
    v = [np.zeros_like(w), np.zeros_like(b)]
    for t in range(1, steps + 1):
        g = (softmax(x.matmul(w) + b) - onehot) / n
        grads = [x.t_matmul(g) + l2 * w, g.sum(axis=0)]
        for i, (p, gr) in enumerate(zip((w, b), grads)):
            m[i] = 0.9 * m[i] + 0.1 * gr
            v[i] = 0.999 * v[i] + 0.001 * gr * gr
            p -= lr * (m[i] / (1 - 0.9**t)) / (np.sqrt(v[i] / (1 - 0.999**t)) + 1e-8)
    return lambda xx: xx.matmul(w) + b


def train_naive_bayes(x, y, n_classes, alpha=0.5):
    counts = np.stack([x.select(y == c).t_matmul(np.ones((int((y == c).sum()), 1)))[:, 0]
                       for c in range(n_classes)]) + alpha
    log_lik = np.log(counts / counts.sum(axis=1, keepdims=True))
    log_prior = np.log(np.bincount(y, minlength=n_classes) / len(y))
    return lambda xx: xx.matmul(log_lik.T) + log_prior


# ---- coverage -----------------------------------------------------------------------------------------
def damerau1(a, b):
    """True when b is one adjacent swap, deletion, insertion or substitution away from a."""
    if a == b or abs(len(a) - len(b)) > 1:
        return False
    if len(a) == len(b):
        diff = [i for i in range(len(a)) if a[i] != b[i]]
        return len(diff) == 1 or (len(diff) == 2 and diff[1] == diff[0] + 1 and a[diff[0]] == b[diff[1]]
                                  and a[diff[1]] == b[diff[0]])
    if len(a) > len(b):
        a, b = b, a
    return any(b[:i] + b[i + 1:] == a for i in range(len(b)))


def grammar_words(grammar):
    """Every word written anywhere in the grammar (literal text of all slots, frames and templates)."""
    words = set()

    def walk(tree):
        for node in tree:
            if node[0] == "lit":
                words.update(gen.tokenize(node[1]))
            elif node[0] == "alt":
                for seq in node[1]:
                    walk(seq)

    for lst in list(grammar.slots.values()) + [grammar.frames] + [c.templates for c in grammar.cases.values()]:
        for alt in lst.items:
            walk(alt.tree)
            for ftree in alt.fields.values():
                walk(ftree)
    return words


def coverage(dev_rows, generated_texts, in_grammar=frozenset()):
    vocab = {}
    for t in generated_texts:
        for tok in gen.tokenize(t):
            vocab[tok] = vocab.get(tok, 0) + 1
    occurrences = [tok for _, r in dev_rows for tok in gen.tokenize(r)]
    covered = sum(1 for tok in occurrences if tok in vocab)
    distinct = sorted(set(occurrences))
    missing = {}
    for tok in occurrences:
        if tok not in vocab:
            missing[tok] = missing.get(tok, 0) + 1
    # A missing word one typo away from a word the generator uses (seen 3+ times) is a typo in the dev set.
    common = [w for w, c in vocab.items() if c >= 3 and len(w) >= 3]
    # A missing word the grammar does contain was just not drawn in this sample.
    not_drawn = sorted(w for w in missing if w in in_grammar)
    typo_like = sorted(w for w in missing if w not in in_grammar and len(w) >= 4
                       and any(damerau1(w, c) for c in common))
    other = sorted(w for w in missing if w not in typo_like and w not in not_drawn)
    return {
        "token_coverage": covered / len(occurrences),
        "type_coverage": sum(1 for w in distinct if w in vocab) / len(distinct),
        "dev_tokens": len(occurrences), "dev_distinct": len(distinct), "generated_vocabulary": len(vocab),
        "missing_in_grammar_not_drawn": not_drawn, "missing_typo_like": typo_like, "missing_other": other,
        "token_coverage_without_dev_typos": (covered / (len(occurrences) - sum(missing[w] for w in typo_like))),
    }, vocab


def generic_vocabulary(grammar, rng, draws=400):
    """Tokens of the grammar's shared, case-free phrases (sampled generously)."""
    words = set()
    for name in GENERIC_SLOTS:
        for _ in range(draws):
            alt = grammar.slots[name].pick(rng)
            words.update(gen.tokenize(grammar._expand(alt.tree, "K-A1", rng, {}, 0)))
            for ftree in alt.fields.values():
                words.update(gen.tokenize(grammar._expand(ftree, "K-A1", rng, {}, 0)))
    return words


FUNCTION_WORDS = set("a an the it is are am be this that these those there here to of in on at for with and or "
                     "but so do does did not no i you he she they we me him her them my your his its their "
                     "what why how where which who like just now then very too too again one".split())


def evaluate(dev_rows, train_per_case, coverage_per_case, seed, show_errors=False):
    g = gen.load_grammar()
    cases = list(g.cases)
    case_type = {c: TYPES.index(g.cases[c].type) for c in cases}
    case_scen = {c: g.cases[c].scenario for c in cases}

    cov_texts = [t for _, t in gen.generate_all(coverage_per_case, seed + 1000, g)]
    cov, vocab = coverage(dev_rows, cov_texts, grammar_words(g))

    train = gen.generate_all(train_per_case, seed, g)
    train_docs = [features(t) for _, t in train]
    space = FeatureSpace(train_docs)
    x_train = space.matrix(train_docs)
    y_case = np.array([cases.index(c) for c, _ in train])
    y_type = np.array([case_type[c] for c, _ in train])
    x_dev = space.matrix([features(r) for _, r in dev_rows])
    d_case = np.array([cases.index(c) for c, _ in dev_rows])
    d_type = np.array([case_type[c] for c, _ in dev_rows])
    scen_mask = np.array([[0.0 if case_scen[c] == case_scen[dc] else -np.inf for c in cases]
                          for dc, _ in dev_rows])

    generic = generic_vocabulary(g, gen.case_rng(seed, "generic")) | FUNCTION_WORDS
    vague = np.array([all(t in generic or t not in vocab for t in gen.tokenize(r)) for _, r in dev_rows])

    results = {}
    for name, trainer in (("logistic_regression", train_logreg), ("naive_bayes", train_naive_bayes)):
        type_pred = trainer(x_train, y_type, 4)(x_dev).argmax(axis=1)
        case_scores = trainer(x_train, y_case, len(cases))(x_dev)
        case_pred = case_scores.argmax(axis=1)
        case_pred_scen = (case_scores + scen_mask).argmax(axis=1)
        ok_type = type_pred == d_type
        res = {
            "type_accuracy": float(ok_type.mean()),
            "type_accuracy_non_vague": float(ok_type[~vague].mean()),
            "type_accuracy_vague": float(ok_type[vague].mean()) if vague.any() else None,
            "case_accuracy_16": float((case_pred == d_case).mean()),
            "case_accuracy_given_scenario": float((case_pred_scen == d_case).mean()),
            "case_accuracy_given_scenario_non_vague": float((case_pred_scen == d_case)[~vague].mean()),
            "type_from_case_accuracy": float((np.array([case_type[cases[i]] for i in case_pred_scen])
                                              == d_type).mean()),
        }
        conf = np.zeros((4, 4), dtype=int)
        for t, p in zip(d_type, type_pred):
            conf[t, p] += 1
        res["type_confusion"] = conf.tolist()
        if show_errors:
            res["errors"] = [f"{dev_rows[i][0]} -> {TYPES[type_pred[i]]} / {cases[case_pred_scen[i]]}"
                             f"{' (vague)' if vague[i] else ''}: {dev_rows[i][1]}"
                             for i in range(len(dev_rows)) if not ok_type[i] or case_pred_scen[i] != d_case[i]]
        results[name] = res

    # Grammar lines that are whole sentences (no slot, no alternative) and equal a dev reminder: the grammar
    # must not contain the dev set (single words are never emitted alone, so they are not counted).
    literal_lines = []
    for lst in list(g.slots.values()) + [g.frames] + [c.templates for c in g.cases.values()]:
        for alt in lst.items:
            if len(alt.tree) == 1 and alt.tree[0][0] == "lit":
                literal_lines.append(alt.tree[0][1])
    dev_tokens = {tuple(gen.tokenize(r)): r for _, r in dev_rows}
    copied = sorted({dev_tokens[tuple(gen.tokenize(t))] for t in literal_lines
                     if len(gen.tokenize(t)) >= 2 and tuple(gen.tokenize(t)) in dev_tokens})

    leak_texts = {tuple(gen.tokenize(t)) for _, t in gen.generate_all(max(coverage_per_case, 500), seed + 2000, g)}
    leaked = [r for _, r in dev_rows if tuple(gen.tokenize(r)) in leak_texts]
    return {
        "tokenizer": gen.TOKENIZER_NAME,
        "dev_reminders": len(dev_rows),
        "train_reminders": len(train), "features": len(space.index),
        "coverage_per_case": coverage_per_case,
        "coverage": cov,
        "vague_dev_reminders": int(vague.sum()),
        "vague_examples": [r for (_, r), v in zip(dev_rows, vague) if v],
        "classifiers": results,
        "dev_reproduced_exactly": leaked,
        "grammar_lines_equal_to_dev": copied,
    }


def print_report(r):
    c = r["coverage"]
    print(f"tokenizer: {r['tokenizer']}; dev reminders: {r['dev_reminders']}")
    print(f"coverage over {r['coverage_per_case']} generated reminders per case "
          f"(generated vocabulary {c['generated_vocabulary']} words):")
    print(f"  dev tokens covered:         {c['token_coverage']:.3f} of {c['dev_tokens']}")
    print(f"  dev distinct words covered: {c['type_coverage']:.3f} of {c['dev_distinct']}")
    print(f"  tokens covered, dev typos set aside: {c['token_coverage_without_dev_typos']:.3f}")
    print(f"  missing, in the grammar but not drawn:   {' '.join(c['missing_in_grammar_not_drawn']) or '-'}")
    print(f"  missing, one typo from a generated word: {' '.join(c['missing_typo_like']) or '-'}")
    print(f"  missing, other:                          {' '.join(c['missing_other']) or '-'}")
    print(f"vague dev reminders (no content word): {r['vague_dev_reminders']}: "
          + " | ".join(r["vague_examples"]))
    print(f"text-only classifiers trained on {r['train_reminders']} generated reminders "
          f"({r['features']} unigram+bigram features), scored on the dev set:")
    for name, res in r["classifiers"].items():
        va = res["type_accuracy_vague"]
        print(f"  {name}:")
        print(f"    type accuracy (4 classes):          {res['type_accuracy']:.3f}   non-vague "
              f"{res['type_accuracy_non_vague']:.3f}   vague {'-' if va is None else f'{va:.3f}'}")
        print(f"    case accuracy (16 classes):         {res['case_accuracy_16']:.3f}")
        print(f"    case accuracy given the scenario:   {res['case_accuracy_given_scenario']:.3f}   non-vague "
              f"{res['case_accuracy_given_scenario_non_vague']:.3f}")
        print(f"    type via the case (given scenario): {res['type_from_case_accuracy']:.3f}")
        print(f"    type confusion (rows truth, cols predicted; {', '.join(t[6:] for t in TYPES)}): "
              f"{res['type_confusion']}")
        for e in res.get("errors", []):
            print(f"      {e}")
    print(f"grammar lines that equal a dev reminder: {len(r['grammar_lines_equal_to_dev'])}"
          + (": " + " | ".join(r["grammar_lines_equal_to_dev"]) if r["grammar_lines_equal_to_dev"] else ""))
    print(f"dev reminders the generator reproduces exactly: {len(r['dev_reproduced_exactly'])}"
          + (": " + " | ".join(r["dev_reproduced_exactly"]) if r["dev_reproduced_exactly"] else ""))


HEADLINE = ("type_accuracy", "type_accuracy_non_vague", "case_accuracy_16", "case_accuracy_given_scenario",
            "case_accuracy_given_scenario_non_vague")


def summarize_seeds(dev, train_per_case, coverage_per_case, seeds):
    """The headline numbers over several generator seeds: a grammar change should move the mean, not one
    lucky draw."""
    runs = [evaluate(dev, train_per_case, coverage_per_case, s) for s in seeds]
    out = {"seeds": seeds, "vague_dev_reminders": runs[0]["vague_dev_reminders"]}
    for key in ("token_coverage", "type_coverage"):
        vals = [r["coverage"][key] for r in runs]
        out[key] = {"mean": float(np.mean(vals)), "min": min(vals), "max": max(vals)}
    out["dev_reproduced_exactly"] = {"mean": float(np.mean([len(r["dev_reproduced_exactly"]) for r in runs]))}
    for name in runs[0]["classifiers"]:
        out[name] = {}
        for key in HEADLINE + ("type_accuracy_vague",):
            vals = [r["classifiers"][name][key] for r in runs]
            if None in vals:  # no vague reminder in this set
                continue
            out[name][key] = {"mean": float(np.mean(vals)), "min": min(vals), "max": max(vals)}
    return out


def format_summary(s, seeds):
    f = lambda d: f"{d['mean']:.3f} (min {d['min']:.3f}, max {d['max']:.3f})"  # noqa: E731
    lines = [f"over generator seeds {','.join(map(str, seeds))} "
             f"({s['vague_dev_reminders']} vague dev reminders):",
             f"  dev token coverage:         {f(s['token_coverage'])}",
             f"  dev distinct-word coverage: {f(s['type_coverage'])}",
             f"  dev reminders reproduced exactly (mean): {s['dev_reproduced_exactly']['mean']:.1f}"]
    for name in ("logistic_regression", "naive_bayes"):
        lines.append(f"  {name}:")
        for key in HEADLINE + ("type_accuracy_vague",):
            if key in s[name]:
                lines.append(f"    {key:40s} {f(s[name][key])}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Score the reminder grammar against human-written reminders.")
    ap.add_argument("--dev", default=default_dev_path(), help="TSV with columns case, reminder")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--seeds", help="comma-separated seeds: run each and print mean, min and max of the "
                                    "headline numbers (e.g. 1,2,3,4,5)")
    ap.add_argument("--train-per-case", type=int, default=400)
    ap.add_argument("--coverage-per-case", type=int, default=200)
    ap.add_argument("--json", action="store_true", help="print the results as JSON")
    ap.add_argument("--show-errors", action="store_true", help="list the dev reminders classified wrongly")
    ap.add_argument("--require-type-accuracy", type=float, metavar="A",
                    help="exit 1 unless both classifiers reach type accuracy A on the dev set and no grammar "
                         "line is a dev reminder (a regression guard for grammar edits)")
    ap.add_argument("--skip-if-missing", action="store_true",
                    help="exit 77 (ctest's 'skipped') when the dev file does not exist")
    a = ap.parse_args(argv)
    try:
        if a.train_per_case < 1 or a.coverage_per_case < 1:
            raise ValueError("--train-per-case and --coverage-per-case must be >= 1")
        if a.skip_if_missing and not os.path.exists(a.dev):
            print(f"evaluate_on_dev.py: {a.dev} not found; skipped", file=sys.stderr)
            return 77
        dev = read_reminders_tsv(a.dev, set(gen.CASE_IDS))
        seeds = [int(x) for x in a.seeds.split(",")] if a.seeds else None
        if seeds is not None:
            summary = summarize_seeds(dev, a.train_per_case, a.coverage_per_case, seeds)
            print(json.dumps(summary, indent=1) if a.json else format_summary(summary, seeds))
            return 0
        r = evaluate(dev, a.train_per_case, a.coverage_per_case, a.seed, a.show_errors)
    except (OSError, ValueError) as e:
        print(f"evaluate_on_dev.py: error: {e}", file=sys.stderr)
        return 2
    if a.json:
        print(json.dumps(r, indent=1))
    else:
        print_report(r)
    if a.require_type_accuracy is not None:
        worst = min(res["type_accuracy"] for res in r["classifiers"].values())
        if worst < a.require_type_accuracy:
            print(f"evaluate_on_dev.py: type accuracy {worst:.3f} < required {a.require_type_accuracy}",
                  file=sys.stderr)
            return 1
        if r["grammar_lines_equal_to_dev"]:
            print("evaluate_on_dev.py: the grammar contains dev reminders: "
                  + " | ".join(r["grammar_lines_equal_to_dev"]), file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
