// Umbrella header for focrt::protocol, the moteus-compatible CAN-FD register protocol shared by firmware
// and host. Include the individual headers in firmware code that needs only part of it.
#pragma once

#include "focrt/protocol/can_id.hpp"
#include "focrt/protocol/client.hpp"
#include "focrt/protocol/diagnostic.hpp"
#include "focrt/protocol/frame_parser.hpp"
#include "focrt/protocol/frame_writer.hpp"
#include "focrt/protocol/mode.hpp"
#include "focrt/protocol/register_server.hpp"
#include "focrt/protocol/registers.hpp"
#include "focrt/protocol/varuint.hpp"
#include "focrt/protocol/wire.hpp"
