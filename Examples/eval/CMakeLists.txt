# The library target is dymslam_eval, so the program's target has another name;
# the binary is still build/bin/dymslam_eval.
add_executable(dymslam_eval_app dymslam_eval.cc)
set_target_properties(dymslam_eval_app PROPERTIES OUTPUT_NAME dymslam_eval)
target_link_libraries(dymslam_eval_app PRIVATE dymslam_eval CLI11::CLI11)
