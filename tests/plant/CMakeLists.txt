include(description.cmake)
include(dynamics.cmake)
