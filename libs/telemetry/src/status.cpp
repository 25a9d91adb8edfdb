#include "focrt/telemetry/status.hpp"

#include "dds/dds.h"

namespace focrt::telemetry {

Status status_from_dds(std::int32_t dds_return) noexcept {
  if (dds_return >= 0) return Status::kOk;
  switch (dds_return) {
    case DDS_RETCODE_BAD_PARAMETER:
      return Status::kBadArgument;
    case DDS_RETCODE_TIMEOUT:
      return Status::kTimeout;
    case DDS_RETCODE_NO_DATA:
      return Status::kNoData;
    case DDS_RETCODE_OUT_OF_RESOURCES:
      return Status::kOutOfResources;
    case DDS_RETCODE_PRECONDITION_NOT_MET:
    case DDS_RETCODE_ALREADY_DELETED:
      return Status::kPreconditionNotMet;
    default:
      return Status::kError;
  }
}

const char* to_string(Status status) noexcept {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kError:
      return "error";
    case Status::kBadArgument:
      return "bad argument";
    case Status::kTimeout:
      return "timeout";
    case Status::kNoData:
      return "no data";
    case Status::kOutOfResources:
      return "out of resources";
    case Status::kPreconditionNotMet:
      return "precondition not met";
  }
  return "unknown";
}

}  // namespace focrt::telemetry
