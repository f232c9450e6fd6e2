#pragma once
// Parameters of the local_mapper component's DDS glue, besides KnownMapParams
// (both are read from the component's one flat `params:` map).
#include "swarmsight/common/params.hpp"

namespace swarmsight::mapping {

struct MapperComponentParams {
  double pose_max_age = 0.1;    ///< [s] the odometry sample used as sensor origin must be this close to the cloud
  double pose_history_s = 2.0;  ///< [s] odometry kept for looking up sensor origins

  template <class V>
  void visit(V& v) {
    v("pose_max_age", pose_max_age, "s",
      "a cloud is inserted only if an odometry sample is within this of its stamp", params::positive());
    v("pose_history_s", pose_history_s, "s", "odometry history kept for sensor origins", params::positive());
  }
};

}  // namespace swarmsight::mapping
