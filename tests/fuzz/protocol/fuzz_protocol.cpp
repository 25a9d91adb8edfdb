// libFuzzer target: each input is one CAN-FD payload. It is parsed, served through a CheckingHandler (with
// or without the reply bit, in float as on the MCU or in double as on the host) and parsed as a servo
// reply. Invariants: a frame the parser rejects reaches the handler not at all; every reply is a
// valid frame of a CAN-FD length <= 64 bytes and exists only when the reply bit was set.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>

#include "checking_handler.hpp"
#include "focrt/protocol/protocol.hpp"

namespace {

using namespace focrt::protocol;

void require(bool ok) {
  if (!ok) std::abort();
}

template <typename T>
void serve_once(std::span<const std::uint8_t> payload, bool reply_bit, bool frame_ok) {
  fuzz::CheckingHandler<T> handler;
  RegisterServer<fuzz::CheckingHandler<T>, T> server(handler, 1);
  const std::uint32_t id = make_can_id({0, 1, reply_bit, 0});
  const ServeResult r = server.serve(id, payload);
  require(r.parse.ok() == frame_ok);
  require(handler.depth == 0);
  if (!frame_ok) {
    require(handler.calls == 0);
    require(!r.send_reply);
    return;
  }
  if (!r.send_reply) return;
  require(reply_bit);
  require(r.reply_id == 0x100u);
  require(r.reply.size() <= kMaxFrameBytes);
  require(round_up_fd_length(r.reply.size()) == r.reply.size());
  ParsedFrame check;
  require(check.parse(r.reply).ok());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> payload(data, size);
  ParsedFrame frame;
  const bool ok = frame.parse(payload).ok();
  if (ok) {
    for (const Operation& op : frame.operations()) {
      if (op.kind == OpKind::kWrite || op.kind == OpKind::kReply) {
        require(op.data_offset + static_cast<std::size_t>(op.count) * value_size(op.type) <= size);
        for (std::uint32_t i = 0; i < op.count; ++i) (void)frame.value(op, i);
      }
      if (op.kind == OpKind::kStreamClientToServer || op.kind == OpKind::kStreamServerToClient ||
          op.kind == OpKind::kStreamServerToClientFlow) {
        require(op.data_offset + static_cast<std::size_t>(op.count) <= size);
        require(frame.stream_bytes(op).size() == op.count);
      }
    }
  } else {
    require(frame.operations().empty());
  }
  // One serve per input keeps the rate up; the byte sum picks the reply bit and the scalar, so mutation
  // explores all four combinations.
  unsigned sum = 0;
  for (const std::uint8_t b : payload) sum += b;
  const bool reply_bit = (sum & 1u) == 0;
  if ((sum & 2u) == 0) {
    serve_once<float>(payload, reply_bit, ok);
  } else {
    serve_once<double>(payload, reply_bit, ok);
  }

  ServoState<double> state;
  require(parse_servo_reply(payload, state).ok() == ok);
  return 0;
}
