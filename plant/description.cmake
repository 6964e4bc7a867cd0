# Robot description: URDF (urdfdom) + robot YAML loading; leg_kinematics.h is header-only.
target_sources(landkit_plant PRIVATE robot_loader.cc)
# The loader pre-checks the URDF XML with TinyXML (the parser urdfdom
# uses; libtinyxml-dev is a dependency of liburdfdom-dev) to report errors with line numbers.
find_library(LANDKIT_TINYXML_LIBRARY tinyxml REQUIRED)
find_path(LANDKIT_TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
target_include_directories(landkit_plant PRIVATE ${LANDKIT_TINYXML_INCLUDE_DIR})
target_link_libraries(landkit_plant PRIVATE ${LANDKIT_TINYXML_LIBRARY})
