"""Python client of the Ascent gRPC service (package ``ascent.v1``).

The protobuf/gRPC stubs are generated from ``proto/`` by ``clients/python/gen.sh`` into
``ascent_client/_generated`` (not committed). ``pb`` is the messages module, ``pb_grpc`` the
stubs module.
"""

try:
    from ._generated.ascent.v1 import ascent_pb2 as pb
    from ._generated.ascent.v1 import ascent_pb2_grpc as pb_grpc
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "ascent_client: the gRPC stubs are missing or stale; run clients/python/gen.sh "
        f"(needs grpcio-tools) first ({e})"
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
