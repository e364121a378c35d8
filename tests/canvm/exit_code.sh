# The runner must hand back the script's own exit code (the test expects 7).
echo "exiting with 7"
exit 7
