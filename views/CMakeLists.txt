# The model of the views, below both programs: the tracked head and its eyes, the screens' off-axis and
# the cube faces' views planned from them, and how a view's depth is written. The gateway requests these
# views; every display node plans the same ones for the tick's head, to draw its screens.
add_library(hrr_views head_pose.cpp menu_panel.cpp navigation.cpp pose_prediction.cpp view_planner.cpp)
target_link_libraries(hrr_views PUBLIC hrr_config hrr_protocol PRIVATE hrr_warnings)
