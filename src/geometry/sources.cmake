# geometry: camera model, rigid transforms, planes, the rig and its stereo rectification.
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/camera_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rigid_transform.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_rectification.cpp
)
