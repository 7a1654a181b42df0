# ms-intercept parameters of the omni3 stack (robots/omni3/stack.yaml, var intercept_params).
# Empty: the project's rules are the defaults of ControllerParams (modules/intercept/README.md);
# `ms-campaign --rules paper` passes tools/campaign/rules/intercept_paper.yaml instead.
