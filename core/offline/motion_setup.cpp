#include "kinedex/core/offline/motion_setup.hpp"

#include "kinedex/core/offline/rig_map.hpp"

namespace kinedex {

StreamSetup setup_for(const Motion& m, UpAxis up) {
    StreamSetup s;
    s.skeleton = m.skeleton;
    s.rig = map_rig(m.skeleton, m.path);
    s.z_up = is_z_up(m, s.rig, up);
    s.fps = m.fps;
    s.units = rest_body_units(m.skeleton, s.rig);
    s.name = m.path;
    return s;
}

}  // namespace kinedex
