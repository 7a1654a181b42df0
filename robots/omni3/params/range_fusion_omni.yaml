# ms-range-fusion --mode omni parameters of the omni3 stack (var fusion_params).
# Empty: the defaults of OmniConfig (modules/range_fusion/include/ms/range_fusion/omni_fusion.h),
# made for the shipped 360-beam / 3 mm scan.
