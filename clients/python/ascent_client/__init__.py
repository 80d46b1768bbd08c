"""Python client of the Ascent gRPC service (package ``ascent.v1``).

The protobuf/gRPC stubs in ``ascent_client/_generated`` are generated from ``proto/`` by
``clients/python/gen.sh`` and committed (a test fails when they are stale), so ``pip install
clients/python`` needs no build step. ``pb`` is the messages module, ``pb_grpc`` the stubs
module. The pygmo bridge is ``ascent_client.pygmo_bridge`` (``pip install
'clients/python[pygmo]'``); it is not imported here, so the client works without pygmo.
"""

try:
    from ._generated.ascent.v1 import ascent_pb2 as pb
    from ._generated.ascent.v1 import ascent_pb2_grpc as pb_grpc
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "ascent_client: the gRPC stubs in ascent_client/_generated cannot be imported "
        f"({e}); they need grpcio>=1.85.4 and protobuf>=7.35.1 (pyproject.toml). In a source "
        "tree, clients/python/gen.sh regenerates them"
    ) from e

from .client import (
    DEFAULT_COORDINATOR,
    AscentClient,
    JobFailed,
    front,
    is_terminal,
    state_name,
    verification,
)
from .jobspec import JobSpecError, job_from_dict, load_job

__all__ = [
    "AscentClient",
    "DEFAULT_COORDINATOR",
    "JobFailed",
    "JobSpecError",
    "front",
    "is_terminal",
    "job_from_dict",
    "load_job",
    "pb",
    "pb_grpc",
    "state_name",
    "verification",
]
