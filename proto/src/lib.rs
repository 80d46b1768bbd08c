//! Generated gRPC code for package `ascent.v1` (see `proto/ascent/v1/ascent.proto`).
//!
//! The proto is compiled at build time with protox, so no system `protoc` is needed.
//! [`FILE_DESCRIPTOR_SET`] feeds gRPC server reflection.

/// Messages, the `Evaluator` and `Coordinator` clients and servers of `ascent.v1`.
#[allow(clippy::all, missing_docs)]
pub mod v1 {
    tonic::include_proto!("ascent.v1");
}

pub use v1 as pb;

pub mod codec;

/// Encoded `FileDescriptorSet` of `ascent.v1`, for tonic-reflection.
pub const FILE_DESCRIPTOR_SET: &[u8] = tonic::include_file_descriptor_set!("ascent_v1_descriptor");

/// Default encode/decode message limit (64 MiB): a batch of 10,000 vectors of 200 doubles is 16 MB.
pub const MAX_MESSAGE_BYTES: usize = 64 * 1024 * 1024;
