// Joint reactions: recursive Newton-Euler, per-sample histories and RMS tables (one header each;
// this one includes them all). The regressor is private to libcfw: objectives see ReactionModel.
#pragma once

#include <cfw/newton_euler.hpp>
#include <cfw/reaction_history.hpp>
