#pragma once
// Names OpenVDB's grid base class without its ~20 s of headers, for molten's public headers.

#include <openvdb/version.h>

#include <memory>

namespace openvdb {
OPENVDB_USE_VERSION_NAMESPACE
namespace OPENVDB_VERSION_NAME {
class GridBase;
}
}  // namespace openvdb

namespace molten {
using GridPtr = std::shared_ptr<openvdb::GridBase>;
using ConstGridPtr = std::shared_ptr<const openvdb::GridBase>;
}  // namespace molten
