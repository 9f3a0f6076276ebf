#include "sinew/common/Protocol.hpp"

#include <google/protobuf/io/coded_stream.h>

namespace sinew {

std::string encode_envelope(const v1::Envelope& envelope) {
  return envelope.SerializeAsString();
}

DecodeStatus decode_envelope(std::string_view header, std::string_view body, std::size_t max_bytes,
                             v1::Envelope& out) {
  if (header != kProtocolHeader)
    return DecodeStatus::kBadHeader;
  if (body.size() > max_bytes)
    return DecodeStatus::kTooLarge;
  google::protobuf::io::CodedInputStream in(reinterpret_cast<const std::uint8_t*>(body.data()),
                                            static_cast<int>(body.size()));
  in.SetTotalBytesLimit(static_cast<int>(max_bytes));
  out.Clear();
  if (!out.MergeFromCodedStream(&in) || !in.ConsumedEntireMessage()) {
    return DecodeStatus::kMalformed;
  }
  if (out.body_case() == v1::Envelope::BODY_NOT_SET)
    return DecodeStatus::kMalformed;
  return DecodeStatus::kOk;
}

const char* to_string(DecodeStatus status) {
  switch (status) {
    case DecodeStatus::kOk:
      return "ok";
    case DecodeStatus::kBadHeader:
      return "wrong protocol header";
    case DecodeStatus::kTooLarge:
      return "message over the size limit";
    case DecodeStatus::kMalformed:
      return "malformed message";
  }
  return "unknown";
}

}  // namespace sinew
