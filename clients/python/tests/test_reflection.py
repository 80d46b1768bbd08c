"""What a generic gRPC tool (grpcurl, Postman, Kubernetes' gRPC probes) sees: server reflection
and health only, no generated stubs. The descriptors come from the coordinator and workers
(grpc.reflection.v1alpha, served by tonic-reflection) into a fresh protobuf DescriptorPool;
requests are built from those descriptors and sent over a raw channel."""

from __future__ import annotations

import grpc
import pytest
from google.protobuf import descriptor_pool, message_factory
from grpc_reflection.v1alpha.proto_reflection_descriptor_database import (
    ProtoReflectionDescriptorDatabase,
)

# proto/proto/ascent/v1/ascent.proto, service Coordinator: method -> server streaming?
COORDINATOR_METHODS = {
    "SubmitJob": False,
    "GetJob": False,
    "WatchJob": True,
    "GetResult": False,
    "CancelJob": False,
    "ListJobs": False,
    "RegisterWorker": False,
    "RenewLease": False,
    "DeregisterWorker": False,
    "ListWorkers": False,
}


def reflect(addr: str):
    channel = grpc.insecure_channel(addr)
    db = ProtoReflectionDescriptorDatabase(channel)
    return channel, db, descriptor_pool.DescriptorPool(db)


def call(channel, pool, method: str, request_fields: dict):
    """Unary call of ``package.Service/Method`` using reflected descriptors only."""
    service, name = method.rsplit("/", 1)
    m = pool.FindServiceByName(service).FindMethodByName(name)
    req_cls = message_factory.GetMessageClass(m.input_type)
    resp_cls = message_factory.GetMessageClass(m.output_type)
    rpc = channel.unary_unary(
        f"/{service}/{name}",
        request_serializer=lambda r: r.SerializeToString(),
        response_deserializer=resp_cls.FromString,
    )
    return rpc(req_cls(**request_fields), timeout=10)


def test_coordinator_reflection_lists_and_resolves_the_api(cluster):
    channel, db, pool = reflect(cluster.coordinator.addr)
    try:
        services = set(db.get_services())
        assert {
            "ascent.v1.Coordinator",
            "ascent.v1.Evaluator",  # same file descriptor set
            "grpc.health.v1.Health",
        } <= services, services
        svc = pool.FindServiceByName("ascent.v1.Coordinator")
        got = {m.name: m.server_streaming for m in svc.methods}
        assert got == COORDINATOR_METHODS
        assert all(not m.client_streaming for m in svc.methods)
        submit = svc.FindMethodByName("SubmitJob")
        assert submit.input_type.full_name == "ascent.v1.SubmitJobRequest"
        assert submit.output_type.full_name == "ascent.v1.SubmitJobResponse"
        # The job spec is fully described: a tool can build one from the descriptors.
        spec = pool.FindMessageTypeByName("ascent.v1.JobSpec")
        assert {f.name for f in spec.fields} == {
            "name",
            "problem",
            "archipelago",
            "stages",
            "stop",
            "seed",
            "reference_point",
            "on_poison",
            "refine",
        }

        # A call built from reflected descriptors only.
        ws = call(channel, pool, "ascent.v1.Coordinator/ListWorkers", {})
        assert sorted(w.address for w in ws.workers) == sorted(w.url for w in cluster.workers)

        # The health check the Kubernetes gRPC probes make (deploy/k8s: service name).
        health = call(
            channel, pool, "grpc.health.v1.Health/Check", {"service": "ascent.v1.Coordinator"}
        )
        serving = health.DESCRIPTOR.fields_by_name["status"].enum_type.values_by_name["SERVING"]
        assert health.status == serving.number
    finally:
        channel.close()


@pytest.mark.parametrize("index", [0, 1])
def test_worker_reflection_and_health(cluster, index):
    channel, db, pool = reflect(cluster.workers[index].addr)
    try:
        assert "ascent.v1.Evaluator" in set(db.get_services())
        ev = pool.FindServiceByName("ascent.v1.Evaluator")
        assert [m.name for m in ev.methods] == ["EvaluateBatch", "DescribeProblem"]
        health = call(
            channel, pool, "grpc.health.v1.Health/Check", {"service": "ascent.v1.Evaluator"}
        )
        serving = health.DESCRIPTOR.fields_by_name["status"].enum_type.values_by_name["SERVING"]
        assert health.status == serving.number
        # An unknown service name is NOT_FOUND (what a misconfigured probe would get).
        with pytest.raises(grpc.RpcError) as e:
            call(channel, pool, "grpc.health.v1.Health/Check", {"service": "ascent.v1.Nope"})
        assert e.value.code() == grpc.StatusCode.NOT_FOUND
    finally:
        channel.close()
