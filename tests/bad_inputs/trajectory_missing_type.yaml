samples: 11
period: 2
