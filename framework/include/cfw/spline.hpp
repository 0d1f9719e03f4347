// Cubic splines through sampled positions: their velocities and accelerations.
#pragma once

#include <cfw/types.hpp>

namespace cfw {

// Velocities and accelerations of sampled positions from a not-a-knot cubic spline through them
// (the spline's first and second derivatives at the samples).
void differentiate_by_spline(const Vector& time, const Matrix& q, Matrix& qd, Matrix& qdd);

// The same for noisy positions, from a cubic smoothing spline per joint (Reinsch 1967): the spline g
// with the least integral of g''^2 whose RMS deviation from joint j's samples is noise[j], the
// standard deviation of that joint's measurement noise (rad or m). Its ends are natural (g'' = 0).
// smoothed receives g at the samples. A joint with noise 0 gets differentiate_by_spline's
// interpolation; one that even the least-squares straight line fits within its noise gets that line.
void smooth_by_spline(const Vector& time, const Matrix& q, const Vector& noise, Matrix& smoothed, Matrix& qd,
                      Matrix& qdd);

}  // namespace cfw
