// The viewer's camera motions (orbit, pan, zoom about the camera's target) and the camera written
// back as `octrace render` options. Pure functions of the Camera, so they are tested without a
// window (tests/test_viewer_logic.cpp).
#pragma once

#include <string>

#include "octrace/scene.h"

namespace octrace::view {

// Turns the eye about the target: `yaw` radians about the camera's up vector, then `pitch`
// radians about its right vector. A pitch that would bring the view within about a degree of the
// up vector is not applied (the yaw still is), so the camera never flips over the pole. The
// distance to the target and the up vector are kept.
Camera orbit(const Camera& c, float yaw, float pitch);

// Moves eye and target together in the view plane: dx and dy are fractions of the image height
// as seen at the target's distance (dx to the right, dy up).
Camera pan(const Camera& c, float dx, float dy);

// Moves the eye toward the target by the factor 0.9^steps of its distance (steps < 0 moves away).
// The eye stays at least 1e-5 (1 + |target|) from the target, so eye and target stay distinct
// floats and the frame stays valid however far one zooms in.
Camera zoom(const Camera& c, float steps);

// "--eye x,y,z --target x,y,z --up x,y,z --fov f" with every value printed to the nine
// significant digits that give back the same float, so `octrace render` with these options
// renders the viewer's camera exactly.
std::string camera_cli_options(const Camera& c);

}  // namespace octrace::view
