type: csv
file: nothere.csv
