gait: {? [single_support_s]: 0.7}
