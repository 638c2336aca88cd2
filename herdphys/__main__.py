"""``python -m herdphys``: the command line, ending without the interpreter's slow teardown.

Every file a command writes is whole when it returns (written to a temporary name, then
renamed), so once the streams are flushed there is nothing left to do: ``os._exit`` skips
tearing down numba's and matplotlib's modules, which takes a large share of a short run's
time. A command that left threads running (a Dask cluster being closed, say) gets the normal
exit.
"""

import os
import sys
import threading

from herdphys.cli import main

code = main()
if threading.active_count() == 1:
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
raise SystemExit(code)
