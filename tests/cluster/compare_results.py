"""Compare the result tables of two runs of the DAG: ``python tests/cluster/compare_results.py FIRST SECOND``.

The rules and options are picker/compare.py's (also used by ``python -m picker verify``); this script is the
entry point tests/cluster/ci.sh, tests/faults/run.sh and tests/portable/run.sh call.
"""

import sys

from picker.compare import main

if __name__ == "__main__":
    sys.exit(main())
