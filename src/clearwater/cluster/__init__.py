"""Running clearwater on a Dask cluster (``--scheduler``, or a ``distributed.Client``).

- :func:`open_client`: a client for ``tcp://HOST:PORT`` or ``local:N``.
- :func:`enhance_files`: image files and folders, one task a file.
- :class:`Batch`: any module-level function over many small items, one task each.
"""

from .client import open_client, parse_scheduler
from .images import EnhanceSummary, enhance_files
from .tasks import Batch, TaskError

__all__ = ["open_client", "parse_scheduler", "enhance_files", "EnhanceSummary", "Batch", "TaskError"]
