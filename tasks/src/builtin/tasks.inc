// The built-in tasks, one line each: TANDEM_TASK(factory) names a function
// `std::unique_ptr<Task> factory()` defined in a source file of this folder. `tandem list`
// shows them in this order.
TANDEM_TASK(make_moving_contact_task)
TANDEM_TASK(make_force_adapt_task)
TANDEM_TASK(make_coaching_task)
TANDEM_TASK(make_lwr_pair_task)
TANDEM_TASK(make_box_carry_task)
