"""Running clearwater on a Dask cluster (``--scheduler``, or a ``distributed.Client``).

- :func:`open_client`: a client for ``tcp://HOST:PORT`` or ``local:N``.
- :func:`enhance_files`: image files and folders, one task a file.
- :func:`enhance_video_on_cluster`: a video, one task a segment between keyframes.
- :func:`process_bag_on_cluster`: a bag's image topic, one task a window of bag time.
- :class:`Batch`: any module-level function over many small items, one task each.

``clearwater.bench.runner.run_jobs(..., client=client)`` runs bench records as tasks.
"""

from .bag import process_bag_on_cluster
from .client import open_client, parse_scheduler
from .images import EnhanceSummary, enhance_files
from .tasks import Batch, TaskError
from .video import enhance_video_on_cluster

__all__ = [
    "open_client",
    "parse_scheduler",
    "enhance_files",
    "EnhanceSummary",
    "enhance_video_on_cluster",
    "process_bag_on_cluster",
    "Batch",
    "TaskError",
]
