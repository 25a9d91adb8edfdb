// The behaviour every focrt::can::Bus backend must show (SocketCAN semantics). The same test bodies run
// against SimBus on the host (tests/unit/can) and against SocketCan on vcan inside a Debian kernel under
// QEMU (tests/integration/can_socketcan): a backend passes only if it behaves like the kernel does.
#pragma once

#include <gtest/gtest.h>

#include <memory>

#include "focrt/can/bus.hpp"

namespace focrt::can::test {

class BusBackend {
 public:
  virtual ~BusBackend() = default;
  virtual const char* name() const = 0;
  virtual void set_up() = 0;  // a fresh, empty bus for one test
  virtual void tear_down() = 0;
  virtual std::unique_ptr<Bus> endpoint() = 0;  // one more node on that bus
};

class BusContract : public ::testing::TestWithParam<BusBackend*> {
 protected:
  void SetUp() override { GetParam()->set_up(); }
  void TearDown() override { GetParam()->tear_down(); }
  std::unique_ptr<Bus> endpoint() {
    auto b = GetParam()->endpoint();
    EXPECT_NE(b, nullptr);
    return b;
  }
};

}  // namespace focrt::can::test
