#!/usr/bin/env python3
"""A BOP results CSV scored against its dataset, as `pose6d eval` does; the report and plots written.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/evaluate.py \\
        --dataset ../shared/data/lmo \\
        --results ../shared/data/bop_results_lmo/gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv --out eval-lmo
"""

import argparse

import pose6d


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dataset", required=True, help="BOP dataset folder (models_eval/, test/, targets)")
    parser.add_argument("--results", required=True, help="BOP results CSV (scene_id,im_id,obj_id,score,R,t,time)")
    parser.add_argument("--out", default="eval_report", help="folder for scores.json, report.md and the plots")
    args = parser.parse_args()

    evaluation = pose6d.evaluate_bop(args.dataset, args.results)
    print(evaluation.summary_table(), end="")
    for warning in evaluation.warnings[:5]:
        print("warning:", warning)
    best = max(evaluation.per_object, key=lambda s: s.mssd["average_recall"])
    print(f"best object by AR_MSSD: obj {best.obj_id} ({best.mssd['average_recall']:.4f})")
    files = evaluation.write_report(args.out)
    print(f"wrote {files['scores_json']}, {files['report_md']} and {len(files['plots'])} plots")


if __name__ == "__main__":
    main()
