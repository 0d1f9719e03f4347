cfw_add_plugin(sevenpoint KIND model SOURCES models/sevenpoint/sevenpoint.cpp)
cfw_add_plugin(rms KIND objective SOURCES objectives/rms/rms.cpp)
cfw_add_plugin(ipopt KIND solver SOURCES solvers/ipopt/ipopt.cpp LIBRARIES PkgConfig::IPOPT)
cfw_add_plugin(nlopt KIND solver SOURCES solvers/nlopt/nlopt.cpp LIBRARIES PkgConfig::NLOPT)
