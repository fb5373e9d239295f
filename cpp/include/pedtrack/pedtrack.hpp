#pragma once
// Umbrella header: includes every public header of pedtrack.
#include "pedtrack/assignment.hpp"
#include "pedtrack/config.hpp"
#include "pedtrack/errors.hpp"
#include "pedtrack/gating.hpp"
#include "pedtrack/kalman.hpp"
#include "pedtrack/motion.hpp"
#include "pedtrack/types.hpp"
#include "pedtrack/version.hpp"
