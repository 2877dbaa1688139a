# Model tests. Each file is optional while it is being written; all are required on main.
function(model_test name)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cc)
    brake_hil_add_gtest(${name} SOURCES ${name}.cc ${ARGN})
  endif()
endfunction()

model_test(brake_pipe_test LIBS models config)
model_test(valve_26c_test LIBS models config)
model_test(ccu_test LIBS models config)
model_test(air_brake_system_test LIBS models config test_utilities)
model_test(train_behaviour_test LIBS models config rt_sim)
model_test(mesh_convergence_test LIBS models config rt_sim)
model_test(loco_brake_test LIBS models)
