name: keys
[links, gravity]: 1
