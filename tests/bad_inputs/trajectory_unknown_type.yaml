type: spline
