[links]: 1
