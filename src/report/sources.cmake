# report: the OUT directory writer (profiles.csv, defects.csv, map.ply, summary.json, the
# pictures and report.html), shared by `pipescan process` and the surface station.
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/atomic_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/html_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/map_images.cpp
  ${CMAKE_CURRENT_LIST_DIR}/plot_drawing.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ply_mesh_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/profile_plot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_summary.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scan_output.cpp
  ${CMAKE_CURRENT_LIST_DIR}/slip_table.cpp
  ${CMAKE_CURRENT_LIST_DIR}/table_files.cpp
)
