#pragma once
// What a course's timing asks of the controller that it may not deliver, found from the course
// alone (`quadnav check` prints it, `fly` and `solve` warn with it).
#include <string>
#include <vector>

#include "quadnav/course/course.hpp"

namespace quadnav {

/// The warnings, in words (none: empty): a target time shorter than the fastest possible travel,
/// and a speed at which the straight flight between two nodes (T_s apart) can cut an obstacle
/// past its inflation, the NMPC constraining the nodes only, its terminal window opening
/// `margin_steps` samples before the target time (OcpOptions::terminal_margin_steps).
std::vector<std::string> timingWarnings(const Course& c, int margin_steps);

}  // namespace quadnav
