// Joint reactions: recursive Newton-Euler, the regressor, per-sample histories and RMS tables (one
// header each; this one includes them all).
#pragma once

#include <cfw/newton_euler.hpp>
#include <cfw/reaction_history.hpp>
#include <cfw/regressor.hpp>
