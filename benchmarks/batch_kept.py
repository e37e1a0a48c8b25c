"""Cost of the kept results of a batch study (``cases/<id>.kept.h5``), as a ratio.

The study of ``benchmarks/batch_throughput.py`` (reference helicopter, cushion
stiffness x seat damping x pilot) with ``case_reports: true`` runs on local threads,
alternately with the kept results written and with :func:`masst.batch.case_store.save_kept`
replaced by a no-op; the case time (first start to last end in the attempt log) is
compared within the same run. The summary's reports are not timed.

Run: ``python benchmarks/batch_kept.py [--cases 16] [--rounds 2] [--chunk-size 16]``.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from batch_throughput import STUDY, _cases, _log_seconds  # a sibling script

import masst.batch.case_store as cs
from masst.batch.runner import run_study
from masst.batch.study import load_study


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=16)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--chunk-size", type=int, default=16)
    args = ap.parse_args(argv)
    save = cs.save_kept
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "study.yaml"
        f.write_text(STUDY.format(cases=_cases(args.cases)).replace("case_reports: false",
                                                                     "case_reports: true"))
        study = load_study(f)
        times = {"with kept results": [], "without": []}
        run_study(study, Path(d) / "warm", workers=1, chunk_size=args.chunk_size, report=False)
        for r in range(args.rounds):
            for name in times:
                keep = name == "with kept results"
                out = Path(d) / f"{'kept' if keep else 'none'}{r}"
                calls = []

                def counted(*a, keep=keep, calls=calls, **k):
                    calls.append(1)
                    return save(*a, **k) if keep else None

                cs.save_kept = counted
                try:
                    run_study(study, out, workers=1, chunk_size=args.chunk_size,
                              report=True)
                finally:
                    cs.save_kept = save
                kept = len(list((out / "cases").glob("*.kept.h5")))
                times[name].append(_log_seconds(out))
                print(f"round {r}: {name:18s} {times[name][-1]:7.2f} s for {args.cases} cases "
                      f"({len(calls)} kept when computed, {kept} after the summary)")
        a, b = (statistics.median(v) for v in times.values())
        print(f"kept results cost: {a / b:.3f}x the case time without them "
              f"({1e3 * (a - b) / args.cases:.1f} ms per case; loaded-machine timings)")


if __name__ == "__main__":
    main()
