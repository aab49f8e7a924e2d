#include "wheelchair_vs/camera_mount.hpp"

#include "wheelchair_vs/error.hpp"

namespace wvs {

void CameraMount::validate() const {
    require_positive("mount.h", h);
    require_finite("mount.w", w);
    require_finite("mount.l", l);
}

}  // namespace wvs
