// Must NOT compile under the flight rules (-fno-rtti).
struct Base { virtual ~Base() = default; };
struct Derived : Base {};
int main() {
  Derived d;
  Base* b = &d;
  return dynamic_cast<Derived*>(b) != nullptr ? 0 : 1;
}
