#!/usr/bin/python3
"""Which of the detector's decisions cost accuracy: splice two rest decisions by time.

  tools/splice_rest.py RECORDING.db FILTERED.db --from S --to S -o OUT.db [--keep-ours-inside]

RECORDING.db is an imported dataset recording whose truth.at_rest holds the dataset's labels;
FILTERED.db is `jumptrack filter RECORDING.db` (its estimate.zero_velocity holds our detector's
decisions). OUT.db is a copy of RECORDING.db whose truth.at_rest is the labels between --from and
--to (seconds from the first sample) and our decisions elsewhere (--keep-ours-inside: the
reverse). Then `jumptrack filter OUT.db --rest-from-truth` runs the filter with that mix, and
`jumptrack eval` scores it: the difference to the plain runs is the cost of our decisions in (or
outside) that window. docs/accuracy.md uses it on PyShoe.
"""
import argparse
import shutil
import sqlite3
import sys

import numpy as np
import os  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from jt_recording import open_decoded  # noqa: E402  estimate / smoothed from either store


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("recording")
    p.add_argument("filtered")
    p.add_argument("--from", dest="t0", type=float, required=True, help="window start, s from the first sample")
    p.add_argument("--to", dest="t1", type=float, required=True, help="window end, s from the first sample")
    p.add_argument("--keep-ours-inside", action="store_true", help="our decisions inside the window, labels outside")
    p.add_argument("-o", "--output", required=True)
    a = p.parse_args()
    if not a.t1 > a.t0:
        sys.exit("splice_rest.py: --to (%g) must be after --from (%g)" % (a.t1, a.t0))

    ours = open_decoded(a.filtered)
    try:
        est = np.array(ours.execute("select time_ns, zero_velocity from estimate order by time_ns").fetchall(),
                       dtype=np.int64)
    except sqlite3.Error as e:
        sys.exit("splice_rest.py: %s: no estimate table (%s): give the output of `jumptrack filter`" % (a.filtered, e))
    if len(est) == 0:
        sys.exit("splice_rest.py: %s has no estimates: give the output of `jumptrack filter`" % a.filtered)
    shutil.copyfile(a.recording, a.output)
    out = sqlite3.connect(a.output)
    truth = np.array(out.execute("select rowid, time_ns, at_rest from truth order by time_ns").fetchall(),
                     dtype=np.int64)
    if len(truth) == 0 or len(est) != len(truth) or not np.array_equal(est[:, 0], truth[:, 1]):
        out.close()
        sys.exit("splice_rest.py: %s has %d estimate rows, %s %d truth rows at other times: give a recording and "
                 "its own filter output" % (a.filtered, len(est), a.recording, len(truth)))
    t_s = (truth[:, 1] - truth[0, 1]) * 1e-9
    inside = (t_s >= a.t0) & (t_s < a.t1)
    use_labels = ~inside if a.keep_ours_inside else inside
    mixed = np.where(use_labels, truth[:, 2], est[:, 1])
    out.executemany("update truth set at_rest = ? where rowid = ?",
                    [(int(m), int(r)) for m, r in zip(mixed, truth[:, 0])])
    out.commit()
    out.close()
    changed = int(np.sum(mixed != truth[:, 2]))
    where = "ours inside [%g, %g) s, labels outside" if a.keep_ours_inside else "labels inside [%g, %g) s, ours outside"
    print("%s: %s; %d of %d samples differ from the labels" % (a.output, where % (a.t0, a.t1), changed, len(mixed)))


if __name__ == "__main__":
    main()
