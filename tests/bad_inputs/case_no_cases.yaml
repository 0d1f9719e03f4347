solvers: [ipopt]
description: no cases
