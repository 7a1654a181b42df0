# ms-posture parameters of the omni3 stack (robots/omni3/stack.yaml, var posture_params).
# Empty: the project's rules are the defaults of ms::posture::Config (modules/posture/README.md);
# `ms-campaign --rules paper` passes tools/campaign/rules/posture_paper.yaml instead.
