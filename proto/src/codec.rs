//! The gRPC codec of `ascent.v1`: prost's, except that a message that cannot be decoded gets
//! INVALID_ARGUMENT, with a message that starts with the field path, instead of INTERNAL
//! (docs/reliability.md: every refusal names its field; issue #27 item 4).
//!
//! The gRPC status-code guide maps parse errors to INTERNAL. For a server that is the client's
//! fault, not the server's, so the request is refused like any other bad input:
//! `spec.name: invalid string value: data is not UTF-8 encoded (the request is not a valid
//! SubmitJobRequest)`. The same codec decodes responses on the client side, where an
//! undecodable response is reported the same way.

use prost::Message;
use std::marker::PhantomData;
use tonic::codec::{BufferSettings, Codec, DecodeBuf, Decoder};
use tonic::Status;
use tonic_prost::{ProstCodec, ProstEncoder};

/// prost's codec with decode errors mapped to INVALID_ARGUMENT ([`decode_status`]).
#[derive(Debug, Clone)]
pub struct AscentCodec<T, U> {
    _pd: PhantomData<(T, U)>,
}

impl<T, U> Default for AscentCodec<T, U> {
    fn default() -> Self {
        Self { _pd: PhantomData }
    }
}

impl<T, U> Codec for AscentCodec<T, U>
where
    T: Message + Send + 'static,
    U: Message + Default + Send + 'static,
{
    type Encode = T;
    type Decode = U;
    type Encoder = ProstEncoder<T>;
    type Decoder = AscentDecoder<U>;

    fn encoder(&mut self) -> Self::Encoder {
        ProstCodec::<T, U>::raw_encoder(BufferSettings::default())
    }

    fn decoder(&mut self) -> Self::Decoder {
        AscentDecoder { _pd: PhantomData }
    }
}

/// Decodes `U`; a failure becomes [`decode_status`].
#[derive(Debug, Clone)]
pub struct AscentDecoder<U> {
    _pd: PhantomData<U>,
}

impl<U: Message + Default> Decoder for AscentDecoder<U> {
    type Item = U;
    type Error = Status;

    fn decode(&mut self, buf: &mut DecodeBuf<'_>) -> Result<Option<U>, Status> {
        U::decode(buf)
            .map(Some)
            .map_err(|e| decode_status(&e, short_type_name::<U>()))
    }

    fn buffer_settings(&self) -> BufferSettings {
        BufferSettings::default()
    }
}

fn short_type_name<U>() -> &'static str {
    let full = std::any::type_name::<U>();
    full.rsplit("::").next().unwrap_or(full)
}

/// INVALID_ARGUMENT for a message of type `what` that prost could not decode. The message
/// starts with the field path, outermost field first (`spec.name`; `request` when the error
/// is not inside a field), then prost's description.
pub fn decode_status(e: &prost::DecodeError, what: &str) -> Status {
    let (path, description) = split_decode_error(&e.to_string());
    let path = if path.is_empty() {
        "request".to_string()
    } else {
        path.join(".")
    };
    Status::invalid_argument(format!(
        "{path}: {description} (the request is not a valid {what})"
    ))
}

/// Splits prost's `failed to decode Protobuf message: Inner.field: Outer.field: description`
/// into the field names, outermost first, and the description.
fn split_decode_error(text: &str) -> (Vec<String>, String) {
    let mut rest = text
        .strip_prefix("failed to decode Protobuf message: ")
        .unwrap_or(text);
    let mut fields = Vec::new();
    while let Some((head, tail)) = rest.split_once(": ") {
        let is_entry = head.split_once('.').is_some_and(|(m, f)| {
            let ident = |s: &str| {
                !s.is_empty()
                    && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                    && !s.starts_with(|c: char| c.is_ascii_digit())
            };
            ident(m) && ident(f)
        });
        if !is_entry {
            break;
        }
        fields.push(
            head.split_once('.')
                .map(|(_, f)| f.to_string())
                .unwrap_or_default(),
        );
        rest = tail;
    }
    fields.reverse();
    (fields, rest.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pb;

    fn decode<U: Message + Default + std::fmt::Debug>(bytes: &[u8]) -> Status {
        let e = U::decode(bytes).expect_err("undecodable");
        decode_status(&e, short_type_name::<U>())
    }

    /// Invalid UTF-8 in a nested string field, the wrong wire type and garbage bytes: each gets
    /// INVALID_ARGUMENT starting with the field path (reference: the proto's fields
    /// SubmitJobRequest.spec = 1, JobSpec.name = 1).
    #[test]
    fn undecodable_messages_are_invalid_arguments_naming_the_field() {
        let ok = pb::SubmitJobRequest {
            spec: Some(pb::JobSpec {
                name: "AAAA".into(),
                ..Default::default()
            }),
            client_job_id: String::new(),
        }
        .encode_to_vec();
        let bad: Vec<u8> = {
            let i = ok.windows(4).position(|w| w == b"AAAA").unwrap();
            let mut b = ok.clone();
            b[i..i + 4].copy_from_slice(&[0xff, 0xfe, 0xff, 0xfe]);
            b
        };
        let st = decode::<pb::SubmitJobRequest>(&bad);
        assert_eq!(st.code(), tonic::Code::InvalidArgument);
        assert!(
            st.message().starts_with("spec.name: invalid string value"),
            "{}",
            st.message()
        );
        // Field 1 (spec, a message) sent as a varint: wrong wire type.
        let st = decode::<pb::SubmitJobRequest>(&[0x08, 0x01]);
        assert_eq!(st.code(), tonic::Code::InvalidArgument);
        assert!(
            st.message().starts_with("spec: invalid wire type"),
            "{}",
            st.message()
        );
        // Garbage.
        let st = decode::<pb::SubmitJobRequest>(&[0xff; 16]);
        assert_eq!(st.code(), tonic::Code::InvalidArgument);
        assert!(
            st.message().starts_with("request: ")
                && st
                    .message()
                    .ends_with("(the request is not a valid SubmitJobRequest)"),
            "{}",
            st.message()
        );
    }
}
